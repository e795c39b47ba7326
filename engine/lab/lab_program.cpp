#include "lab/lab_program.h"

#include "shaderc/shader_compiler.h"
#include "core/untrusted_file.h"
#include "core/untrusted_text.h"

#include <glslang/MachineIndependent/iomapper.h>
#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <new>

namespace pl {
namespace {

constexpr uint64_t kMaxShaderBytes = uint64_t(1) << 20;
// The compile child's address space: a lab shader compiles in a few MiB, a macro bomb grows by gigabytes.
constexpr uint64_t kCompileMemoryBytes = uint64_t(1) << 30;
constexpr int kOutOfMemoryStatus = 3;
// What a shader's own variables may take per invocation: the driver allocates that for every lane it runs,
// so a student's `vec4 a[268435455]` took lavapipe to 6 GiB.
constexpr uint64_t kMaxPrivateBytes = uint64_t(1) << 20;

// The one uniform block the relaxed rules gather the loose uniforms into.
constexpr const char* kDefaultBlock = "gl_DefaultUniformBlock";

struct Stage {
    std::string path, text;
    std::string shownPath; // the path as compiler messages name it (parseStage); glslang keeps the pointer
    std::unique_ptr<glslang::TShader> shader;
};

// A stage's file, confined to the solution's folder as a scene's files are to theirs: a link out of it, a
// FIFO or a device is refused with what it is (docs/security.md, "Students' folders").
bool readStage(Stage& s, const std::string& dir, const char* file, std::string& errors) {
    try {
        std::vector<unsigned char> bytes = readFileInFolder(dir, file, kMaxShaderBytes);
        s.text.assign(bytes.begin(), bytes.end());
    } catch (const std::exception& e) {
        std::string what = e.what();
        const std::string missing = "does not exist in its folder";
        if (what.size() > missing.size() &&
            what.compare(what.size() - missing.size(), missing.size(), missing) == 0)
            what += std::string(" (a lab solution folder holds ") + kLabVertexFile + " and " +
                    kLabFragmentFile + ")";
        errors += what + "\n";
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
    // The name compiler messages carry, escaped: a folder's name may hold a newline, which would split a
    // message of the log in two.
    s.shownPath = printable(s.path);
    const char* names[] = {s.shownPath.c_str()};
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

// The bytes a module's Function and Private variables take per invocation, from its types and constants
// (saturating: a sum past 2^64 stays at the maximum). SPIR-V declares every type before its use, so one pass
// over the instructions sizes them.
uint64_t privateBytes(const std::vector<uint32_t>& spirv) {
    std::map<uint32_t, uint64_t> typeBytes, constants, pointee;
    auto times = [](uint64_t a, uint64_t b) {
        uint64_t out;
        return mulFits(a, b, out) ? out : UINT64_MAX;
    };
    auto plus = [](uint64_t a, uint64_t b) {
        uint64_t out;
        return addFits(a, b, out) ? out : UINT64_MAX;
    };
    uint64_t total = 0;
    for (size_t at = 5; at < spirv.size();) {
        const uint32_t count = spirv[at] >> 16, op = spirv[at] & 0xFFFF;
        if (count == 0 || at + count > spirv.size()) break;
        const uint32_t* w = &spirv[at];
        switch (op) {
        case 20: // OpTypeBool
            typeBytes[w[1]] = 4;
            break;
        case 21: // OpTypeInt
        case 22: // OpTypeFloat
            if (count >= 3) typeBytes[w[1]] = w[2] / 8;
            break;
        case 23: // OpTypeVector
        case 24: // OpTypeMatrix
            if (count >= 4) typeBytes[w[1]] = times(typeBytes[w[2]], w[3]);
            break;
        case 28: { // OpTypeArray: a length that is no plain constant (a spec constant's expression) is
                   // unbounded
            if (count < 4) break;
            auto length = constants.find(w[3]);
            typeBytes[w[1]] = length == constants.end() ? UINT64_MAX : times(typeBytes[w[2]], length->second);
            break;
        }
        case 30: { // OpTypeStruct
            uint64_t sum = 0;
            for (uint32_t m = 2; m < count; ++m)
                sum = plus(sum, typeBytes[w[m]]);
            typeBytes[w[1]] = sum;
            break;
        }
        case 32: // OpTypePointer
            if (count >= 4) pointee[w[1]] = w[3];
            break;
        case 43: // OpConstant
        case 50: // OpSpecConstant
            if (count >= 4) constants[w[2]] = count >= 5 ? uint64_t(w[4]) << 32 | w[3] : w[3];
            break;
        case 59:                                        // OpVariable
            if (count >= 4 && (w[3] == 6 || w[3] == 7)) // Private, Function
                total = plus(total, typeBytes[uint32_t(pointee[w[1]])]);
            break;
        default:
            break;
        }
        at += count;
    }
    return total;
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
        // An array is reported by its first element, "name[0]": the name is the array's.
        std::string name = u.name;
        if (u.size > 1 && name.size() > 3 && name.compare(name.size() - 3, 3, "[0]") == 0)
            name.resize(name.size() - 3);
        out.uniforms.push_back({name, uint32_t(u.offset), u.glDefineType, uint32_t(std::max(u.size, 1)),
                                uint32_t(std::max(u.arrayStride, 0))});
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

// The child's answer, a LabProgram in a byte stream: sizes first, checked against the bytes there when read.
void put(std::string& out, uint64_t v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put(std::string& out, const std::string& s) {
    put(out, uint64_t(s.size()));
    out += s;
}
void put(std::string& out, const std::vector<uint32_t>& words) {
    put(out, uint64_t(words.size()));
    if (!words.empty()) out.append(reinterpret_cast<const char*>(words.data()), words.size() * 4);
}

std::string serialize(const LabProgram& p) {
    std::string out;
    put(out, p.errors);
    put(out, p.vertexSource);
    put(out, p.fragmentSource);
    put(out, p.vertexSpirv);
    put(out, p.fragmentSpirv);
    put(out, uint64_t(p.blockSize));
    put(out, uint64_t(p.uniforms.size()));
    for (const LabUniform& u : p.uniforms) {
        put(out, u.name);
        put(out, uint64_t(u.offset));
        put(out, uint64_t(uint32_t(u.glType)));
        put(out, uint64_t(u.arraySize));
        put(out, uint64_t(u.arrayStride));
    }
    put(out, uint64_t(p.inputs.size()));
    for (const LabInput& in : p.inputs) {
        put(out, in.name);
        put(out, uint64_t(in.location));
        put(out, uint64_t(uint32_t(in.glType)));
    }
    return out;
}

struct Reader {
    const std::string& bytes;
    size_t at = 0;
    bool ok = true;
    uint64_t number() {
        uint64_t v = 0;
        if (bytes.size() - at < sizeof v) return ok = false, 0;
        std::memcpy(&v, bytes.data() + at, sizeof v);
        at += sizeof v;
        return v;
    }
    std::string text() {
        uint64_t n = number();
        if (!ok || n > bytes.size() - at) return ok = false, std::string();
        std::string s = bytes.substr(at, n);
        at += n;
        return s;
    }
    std::vector<uint32_t> words() {
        uint64_t n = number();
        if (!ok || n > (bytes.size() - at) / 4) return ok = false, std::vector<uint32_t>();
        std::vector<uint32_t> w(n);
        if (n) std::memcpy(w.data(), bytes.data() + at, n * 4); // an empty vector's data() may be null
        at += n * 4;
        return w;
    }
};

bool deserialize(const std::string& bytes, LabProgram& p) {
    Reader r{bytes};
    p.errors = r.text();
    p.vertexSource = r.text();
    p.fragmentSource = r.text();
    p.vertexSpirv = r.words();
    p.fragmentSpirv = r.words();
    p.blockSize = uint32_t(r.number());
    const uint64_t uniforms = r.number();
    for (uint64_t i = 0; r.ok && i < uniforms; ++i) {
        LabUniform u;
        u.name = r.text();
        u.offset = uint32_t(r.number());
        u.glType = int(uint32_t(r.number()));
        u.arraySize = uint32_t(r.number());
        u.arrayStride = uint32_t(r.number());
        p.uniforms.push_back(u);
    }
    const uint64_t inputs = r.number();
    for (uint64_t i = 0; r.ok && i < inputs; ++i) {
        LabInput in;
        in.name = r.text();
        in.location = uint32_t(r.number());
        in.glType = int(uint32_t(r.number()));
        p.inputs.push_back(in);
    }
    return r.ok && r.at == bytes.size();
}

} // namespace

// glslang builds its built-in symbol tables on the first parse for a stage and caches them for the process:
// built here once, from a trusted pair, every child inherits them instead of building its own.
static void warmCompiler() {
    static std::once_flag once;
    std::call_once(once, [] {
        initializeCompiler();
        Stage vs{"warm-up vertex", "#version 330\nvoid main() { gl_Position = vec4(0.0); }\n", {}, nullptr};
        Stage fs{
            "warm-up fragment", "#version 330\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n", {}, nullptr};
        std::string errors;
        parseStage(vs, EShLangVertex, errors);
        parseStage(fs, EShLangFragment, errors);
    });
}

LabProgram compileLabProgramIsolated(const std::string& dir, double timeoutSeconds,
                                     const std::string& fragmentFile) {
    warmCompiler();
    LabProgram failed;
    failed.dir = dir;
    int fds[2];
    if (pipe(fds) != 0) return compileLabProgram(dir, fragmentFile);
    std::fflush(nullptr);
    const pid_t child = fork();
    if (child < 0) {
        close(fds[0]);
        close(fds[1]);
        return compileLabProgram(dir, fragmentFile);
    }
    if (child == 0) {
        close(fds[0]);
        // Whatever the compiler or the C++ runtime would print is the parent's to say, in one line.
        if (int devnull = open("/dev/null", O_WRONLY); devnull >= 0) dup2(devnull, 2);
#if !defined(__SANITIZE_ADDRESS__)
        // A macro that doubles forty times grows by gigabytes a second: bounded, it fails here alone. (ASan
        // reserves terabytes of address space for its shadow, so its builds go without.)
        const rlimit memory{rlim_t(kCompileMemoryBytes), rlim_t(kCompileMemoryBytes)};
        setrlimit(RLIMIT_AS, &memory);
#endif
        std::string bytes;
        try {
            bytes = serialize(compileLabProgram(dir, fragmentFile));
        } catch (const std::bad_alloc&) {
            _exit(kOutOfMemoryStatus);
        }
        for (size_t at = 0; at < bytes.size();) {
            ssize_t n = write(fds[1], bytes.data() + at, bytes.size() - at);
            if (n <= 0) _exit(1);
            at += size_t(n);
        }
        _exit(0);
    }
    close(fds[1]);
    std::string bytes;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
    bool timedOut = false;
    for (;;) {
        const double left =
            std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
        if (left <= 0) {
            timedOut = true;
            break;
        }
        pollfd pfd{fds[0], POLLIN, 0};
        if (poll(&pfd, 1, int(std::min(left * 1000.0, 1000.0)) + 1) < 0 && errno != EINTR) break;
        if (!(pfd.revents & (POLLIN | POLLHUP | POLLERR))) continue;
        char buffer[65536];
        ssize_t n = read(fds[0], buffer, sizeof buffer);
        if (n <= 0) break;
        bytes.append(buffer, size_t(n));
    }
    close(fds[0]);
    if (timedOut) kill(child, SIGKILL);
    int status = 0;
    while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    LabProgram program;
    program.dir = dir;
    if (timedOut) {
        char limit[32];
        std::snprintf(limit, sizeof limit, "%g", timeoutSeconds);
        failed.errors = dir + ": the shader compiler took over " + std::string(limit) + " s on these files\n";
        return failed;
    }
    if (WIFSIGNALED(status)) {
        failed.errors = dir + ": the shader compiler crashed on these files (signal " +
                        std::to_string(WTERMSIG(status)) + ")\n";
        return failed;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == kOutOfMemoryStatus) {
        failed.errors = dir + ": the shader compiler ran out of its " +
                        std::to_string(kCompileMemoryBytes >> 20) + " MiB on these files\n";
        return failed;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !deserialize(bytes, program)) {
        failed.errors = dir + ": the shader compiler failed on these files\n";
        return failed;
    }
    return program;
}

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

LabProgram compileLabProgram(const std::string& dir, const std::string& fragmentFile) {
    initializeCompiler();
    LabProgram out;
    out.dir = dir;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
        out.errors = dir + ": not a folder (a lab solution folder holds " + std::string(kLabVertexFile) +
                     " and " + kLabFragmentFile + ")\n";
        return out;
    }
    Stage vs{(std::filesystem::path(dir) / kLabVertexFile).string(), {}, {}, nullptr};
    Stage fs{(std::filesystem::path(dir) / fragmentFile).string(), {}, {}, nullptr};
    bool read = readStage(vs, dir, kLabVertexFile, out.errors);
    read = readStage(fs, dir, fragmentFile.c_str(), out.errors) && read;
    if (!read) return out;
    // Kept for the grader's reading of how the solution uses its own uniforms (lab_infer.h).
    out.vertexSource = vs.text;
    out.fragmentSource = fs.text;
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
        else if (const uint64_t bytes = privateBytes(*spirv); bytes > kMaxPrivateBytes)
            out.errors += (lang == EShLangVertex ? vs.path : fs.path) + ": its variables take " +
                          (bytes == UINT64_MAX ? std::string("over 2^64") : std::to_string(bytes)) +
                          " bytes per invocation, over phonglab's limit of " +
                          std::to_string(kMaxPrivateBytes >> 20) + " MiB\n";
    }
    return out;
}

} // namespace pl
