#pragma once
// Shader variants as data: which source file and which defines make each module. The build-time compiler,
// the renderer's embedded SPIR-V lookup and F5 hot reload all go through this one table.
#include "shaderc/shader_compiler.h"
#include "core/shading.h"

#include <string>
#include <vector>

namespace pl {

struct ShaderKey {
    ShaderStage stage = ShaderStage::Vertex;
    Interp interp = Interp::Smooth;
    Lighting lighting = Lighting::Fragment;
    Precision precision = Precision::Float32;
    // With interp NoPerspective: carried by smooth as q*w and w (NoPerspectivePath::SmoothOverW).
    bool noperspectiveBySmooth = false;
    // Fragment stage: names its triangle by gl_PrimitiveID, for the id target and the face-normal fallback.
    // Off for display frames that need neither: lavapipe assembles the primitives on the CPU for a fragment
    // shader that reads gl_PrimitiveID, which made a 1M-triangle frame 1.7x as long (docs/architecture.md).
    bool primitiveId = true;
};

std::string shaderModuleName(const ShaderKey& key); // e.g. "scene.frag.smooth.fragment"
ShaderSource shaderSource(const std::string& shaderDir, const ShaderKey& key);
std::vector<ShaderKey> allShaderKeys();

// SPIR-V compiled at build time by phonglab-shaderc and linked into the engine.
struct EmbeddedSpirv {
    const char* name;
    const uint32_t* words;
    size_t wordCount;
};
const EmbeddedSpirv* findEmbeddedSpirv(const std::string& name);

} // namespace pl
