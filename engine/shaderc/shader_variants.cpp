#include "shaderc/shader_variants.h"

namespace pl {

std::string shaderModuleName(const ShaderKey& key) {
    return std::string(key.stage == ShaderStage::Vertex ? "scene.vert" : "scene.frag") + "." +
           name(key.interp) + (key.noperspectiveBySmooth ? "-by-smooth" : "") + "." + name(key.lighting) +
           "." + name(key.precision) +
           (key.stage == ShaderStage::Fragment && !key.primitiveId ? ".no-primid" : "");
}

ShaderSource shaderSource(const std::string& shaderDir, const ShaderKey& key) {
    ShaderSource s;
    s.path = shaderDir + (key.stage == ShaderStage::Vertex ? "/scene.vert" : "/scene.frag");
    s.stage = key.stage;
    // The qualifier is a define, not a copy of the shader: interface.glsl applies it to every shaded varying.
    bool bySmooth = key.noperspectiveBySmooth && key.interp == Interp::NoPerspective;
    s.defines =
        std::string("#define PL_INTERP ") + (bySmooth ? "smooth" : name(key.interp)) +
        "\n#define PL_NOPERSPECTIVE_BY_SMOOTH " + (bySmooth ? "1" : "0") + "\n#define PL_VERTEX_LIGHTING " +
        (key.lighting == Lighting::Vertex ? "1" : "0") + "\n#define PL_PRIMITIVE_ID " +
        (key.stage == ShaderStage::Fragment && !key.primitiveId ? "0" : "1") + "\n#define PL_PRECISION " +
        (key.precision == Precision::Float16   ? "16"
         : key.precision == Precision::Float64 ? "64"
                                               : "32") +
        "\n";
    return s;
}

std::vector<ShaderKey> allShaderKeys() {
    std::vector<ShaderKey> keys;
    for (ShaderStage stage : {ShaderStage::Vertex, ShaderStage::Fragment})
        for (Interp interp : {Interp::Smooth, Interp::Flat, Interp::NoPerspective})
            for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex})
                for (Precision precision : {Precision::Float32, Precision::Float16, Precision::Float64})
                    for (bool bySmooth : {false, true})
                        for (bool primitiveId : {true, false})
                            if ((!bySmooth || interp == Interp::NoPerspective) &&
                                (primitiveId || stage == ShaderStage::Fragment))
                                keys.push_back({stage, interp, lighting, precision, bySmooth, primitiveId});
    return keys;
}

} // namespace pl
