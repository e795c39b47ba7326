#pragma once
// A lab solution's two shaders, in the lab framework's OpenGL style (#version 330, loose uniforms, stage
// interfaces matched by name), compiled for Vulkan with glslang's relaxed rules (docs/lab-shaders.md): the
// loose uniforms become one default uniform block at set 0, binding 0, whose members the compiler lays out
// and reports here, and locations are assigned across the two stages as one linked program.
#include <cstdint>
#include <string>
#include <vector>

namespace pl {

struct LabUniform {
    std::string name;
    uint32_t offset = 0; // in the default uniform block
    int glType = 0;      // GL_FLOAT, GL_FLOAT_VEC3, GL_FLOAT_MAT4, GL_INT, GL_BOOL, ...
    uint32_t arraySize = 1;
    uint32_t arrayStride = 0; // bytes between an array's elements
};

struct LabInput {
    std::string name;
    uint32_t location = 0;
    int glType = 0;
};

struct LabProgram {
    std::string dir;
    std::vector<uint32_t> vertexSpirv, fragmentSpirv;
    std::vector<LabUniform> uniforms;         // the live ones, in the compiler's order
    uint32_t blockSize = 0;                   // 0: the program reads no uniform
    std::vector<LabInput> inputs;             // the vertex stage's
    std::string vertexSource, fragmentSource; // the two files' text, as read
    std::string errors;                       // empty on success, else "file:line: message" lines
    bool ok() const { return errors.empty(); }
};

constexpr const char* kLabVertexFile = "VertexShader.glsl";
constexpr const char* kLabFragmentFile = "FragmentShader.glsl";
// The lab's bonus, where a student hands it in beside the lab's pair (with the same vertex shader).
constexpr const char* kLabBonusFragmentFile = "FragmentShaderBonus.glsl";

// DIR/VertexShader.glsl and DIR/FragmentShader.glsl, compiled and linked. A missing file, a compile or link
// error, or an interface phonglab cannot feed (a sampler, a uniform block of its own, an output other than
// location 0) is in `errors`.
LabProgram compileLabProgram(const std::string& dir, const std::string& fragmentFile = kLabFragmentFile);

// The same in a child process: the compiler parses text a student wrote, and glslang has crashed and hung on
// crafted input before. A crash or a compile that takes longer than timeoutSeconds becomes the folder's
// one-line error, and the caller goes on with the next folder. Call it before any other thread exists (the
// grader compiles every folder before it creates the Vulkan device).
LabProgram compileLabProgramIsolated(const std::string& dir, double timeoutSeconds,
                                     const std::string& fragmentFile = kLabFragmentFile);

const char* glTypeName(int glType); // "float", "vec3", "mat4", ...

} // namespace pl
