#pragma once
// GLSL -> SPIR-V with the glslang library. The one compile path: the build-time tool and F5 hot reload use
// it.
#include <cstdint>
#include <string>
#include <vector>

namespace pl {

enum class ShaderStage { Vertex, Fragment };

struct ShaderSource {
    std::string path; // the file, read from disk; #include resolves relative to its folder
    ShaderStage stage;
    std::string defines; // "#define NAME VALUE" lines prepended to the source
};

struct CompiledShader {
    std::vector<uint32_t> spirv;
    std::string errors; // empty on success, else lines of "file:line: message"
    bool ok() const { return errors.empty(); }
};

CompiledShader compileShader(const ShaderSource& source);

// For the other compile path (lab_program.h): glslang's process set-up, once, and its log as
// "file:line: message" lines, the form users and editors read (glslang writes "ERROR: file:12: 'x' : ...").
void initializeCompiler();
std::string tidyCompilerLog(const std::string& log);

// A block member as the compiler lays it out, for the layout test.
struct ReflectedMember {
    std::string name;
    int offset;
};
std::vector<ReflectedMember> reflectUniforms(const ShaderSource& source);

// The resources and vertex inputs a stage declares, as the compiler sees them, for the layout test.
struct ReflectedBinding {
    std::string block; // the block's name, or a sampler's
    int binding;
    bool storage; // a buffer block (std430), not a uniform block
    bool sampler = false;
    int set = 0;
};
struct ReflectedInput {
    std::string name;
    int location;
    int glType; // GL_FLOAT_VEC3 = 0x8B51, ...
};
struct ReflectedInterface {
    std::vector<ReflectedBinding> bindings;
    std::vector<ReflectedInput> inputs;
};
ReflectedInterface reflectInterface(const ShaderSource& source);

} // namespace pl
