#include "lab_program.h"

#include "shader_compiler.h"
#include "untrusted_file.h"

#include <glslang/MachineIndependent/iomapper.h>
#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <filesystem>
#include <memory>

namespace pl {
namespace {

constexpr uint64_t kMaxShaderBytes = uint64_t(1) << 20;

// The one uniform block the relaxed rules gather the loose uniforms into.
constexpr const char* kDefaultBlock = "gl_DefaultUniformBlock";

struct Stage {
    std::string path, text;
    std::unique_ptr<glslang::TShader> shader;
};

bool readStage(Stage& s, std::string& errors) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(s.path, ec)) {
        errors += s.path + ": no such file (a lab solution folder holds " + kLabVertexFile + " and " +
                  kLabFragmentFile + ")\n";
        return false;
    }
    try {
        std::vector<unsigned char> bytes = readUntrustedFile(s.path, kMaxShaderBytes);
        s.text.assign(bytes.begin(), bytes.end());
    } catch (const std::exception& e) {
        errors += std::string(e.what()) + "\n";
        return false;
    }
    if (s.text.find('\0') != std::string::npos) {
        errors += s.path + ": not a text file\n";
        return false;
    }
    return true;
}

void parseStage(Stage& s, EShLanguage lang, std::string& errors) {
    s.shader = std::make_unique<glslang::TShader>(lang);
    const char* strings[] = {s.text.c_str()};
    const int lengths[] = {int(s.text.size())};
    const char* names[] = {s.path.c_str()};
    s.shader->setStringsWithLengthsAndNames(strings, lengths, names, 1);
    // OpenGL-style GLSL for a Vulkan target: the relaxed rules accept loose uniforms and unlocated
    // varyings, the automatic mapping gives them bindings and locations.
    s.shader->setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
    s.shader->setEnvInputVulkanRulesRelaxed();
    s.shader->setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_3);
    s.shader->setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_6);
    s.shader->setAutoMapBindings(true);
    s.shader->setAutoMapLocations(true);
    s.shader->setGlobalUniformBlockName(kDefaultBlock);
    s.shader->setGlobalUniformSet(0);
    s.shader->setGlobalUniformBinding(0);
    glslang::TShader::ForbidIncluder noIncludes;
    if (!s.shader->parse(GetDefaultResources(), 330, ECoreProfile, false, false,
                         EShMessages(EShMsgSpvRules | EShMsgVulkanRules), noIncludes))
        errors += tidyCompilerLog(s.shader->getInfoLog());
}

// What phonglab can feed: loose uniforms of plain types, vertex inputs it has data for (lab_renderer.h), and
// one color output.
void checkInterface(glslang::TProgram& program, LabProgram& out, const std::string& fragmentPath) {
    for (int i = 0; i < program.getNumUniformBlocks(); ++i) {
        const glslang::TObjectReflection& b = program.getUniformBlock(i);
        if (b.name == kDefaultBlock) {
            out.blockSize = uint32_t(std::max(b.size, 0));
            continue;
        }
        out.errors += out.dir + ": uniform block '" + b.name +
                      "': phonglab fills loose uniforms only (docs/lab-shaders.md)\n";
    }
    for (int i = 0; i < program.getNumUniformVariables(); ++i) {
        const glslang::TObjectReflection& u = program.getUniform(i);
        const glslang::TType* type = u.getType();
        if (type && type->getBasicType() == glslang::EbtSampler) {
            out.errors += out.dir + ": uniform '" + u.name +
                          "': textures are not bound to lab shaders (docs/lab-shaders.md)\n";
            continue;
        }
        if (u.index < 0 || program.getUniformBlock(u.index).name != kDefaultBlock) continue;
        if (u.offset < 0 || !glTypeName(u.glDefineType)[0]) {
            out.errors += out.dir + ": uniform '" + u.name + "': a type phonglab does not fill\n";
            continue;
        }
        out.uniforms.push_back({u.name, uint32_t(u.offset), u.glDefineType, uint32_t(std::max(u.size, 1))});
    }
    for (int i = 0; i < program.getNumPipeInputs(); ++i) {
        const glslang::TObjectReflection& in = program.getPipeInput(i);
        if (in.name.rfind("gl_", 0) == 0 || !in.getType()) continue;
        if (!(in.stages & EShLangVertexMask)) continue;
        out.inputs.push_back({in.name, in.getType()->getQualifier().layoutLocation, in.glDefineType});
    }
    for (int i = 0; i < program.getNumPipeOutputs(); ++i) {
        const glslang::TObjectReflection& o = program.getPipeOutput(i);
        if (o.name.rfind("gl_", 0) == 0 || !o.getType() || !(o.stages & EShLangFragmentMask)) continue;
        if (o.getType()->getQualifier().layoutLocation != 0)
            out.errors +=
                fragmentPath + ": output '" + o.name + "': phonglab draws into one target, at location 0\n";
    }
}

// The GLSL mapper with its resolver, not the default pair: it gives an output and the input of the same name
// one location across the stages (the default numbers each stage on its own, in declaration order).
bool mapAcrossStages(glslang::TProgram& program) {
    glslang::TGlslIoMapper mapper;
    glslang::TDefaultGlslIoResolver resolver(*program.getIntermediate(EShLangVertex));
    return program.mapIO(&resolver, &mapper);
}

} // namespace

const char* glTypeName(int glType) {
    switch (glType) {
    case 0x1406:
        return "float";
    case 0x8B50:
        return "vec2";
    case 0x8B51:
        return "vec3";
    case 0x8B52:
        return "vec4";
    case 0x1404:
        return "int";
    case 0x8B53:
        return "ivec2";
    case 0x8B54:
        return "ivec3";
    case 0x8B55:
        return "ivec4";
    case 0x1405:
        return "uint";
    case 0x8B56:
        return "bool";
    case 0x8B5B:
        return "mat3";
    case 0x8B5C:
        return "mat4";
    default:
        return "";
    }
}

LabProgram compileLabProgram(const std::string& dir) {
    initializeCompiler();
    LabProgram out;
    out.dir = dir;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
        out.errors = dir + ": not a folder (a lab solution folder holds " + std::string(kLabVertexFile) +
                     " and " + kLabFragmentFile + ")\n";
        return out;
    }
    Stage vs{(std::filesystem::path(dir) / kLabVertexFile).string(), {}, nullptr};
    Stage fs{(std::filesystem::path(dir) / kLabFragmentFile).string(), {}, nullptr};
    bool read = readStage(vs, out.errors);
    read = readStage(fs, out.errors) && read;
    if (!read) return out;
    parseStage(vs, EShLangVertex, out.errors);
    parseStage(fs, EShLangFragment, out.errors);
    if (!out.errors.empty()) return out;
    // One program: the linker merges the two stages' default uniform blocks into one layout, and the
    // mapping gives each varying the same location on both sides, by name.
    glslang::TProgram program;
    program.addShader(vs.shader.get());
    program.addShader(fs.shader.get());
    const auto messages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);
    // The GLSL mapper, not the default one: it assigns an output and the input of the same name one
    // location across the stages (the default numbers each stage on its own, in declaration order).
    if (!program.link(messages) || !mapAcrossStages(program)) {
        out.errors = tidyCompilerLog(program.getInfoLog());
        if (out.errors.empty()) out.errors = dir + ": the two shaders do not link\n";
        return out;
    }
    if (!program.buildReflection(EShReflectionAllBlockVariables | EShReflectionAllIOVariables)) {
        out.errors = dir + ": the compiler could not describe the program's interface\n";
        return out;
    }
    checkInterface(program, out, fs.path);
    if (!out.errors.empty()) return out;
    glslang::SpvOptions options;
    options.validate = true;
    for (auto [lang, spirv] :
         {std::pair{EShLangVertex, &out.vertexSpirv}, std::pair{EShLangFragment, &out.fragmentSpirv}}) {
        spv::SpvBuildLogger logger;
        glslang::GlslangToSpv(*program.getIntermediate(lang), *spirv, &logger, &options);
        // The SPIR-V validator's findings are logged, not returned: invalid code never reaches the driver.
        const std::string logged = logger.getAllMessages();
        if (spirv->empty() || logged.find("error") != std::string::npos)
            out.errors += dir + ": SPIR-V generation failed: " + logged;
    }
    return out;
}

} // namespace pl
