#include "shaderc/shader_compiler.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>

namespace pl {
namespace {

bool readText(const std::string& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::stringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

// Resolves #include "x" against the including file's folder, then the top shader's folder.
class FileIncluder : public glslang::TShader::Includer {
  public:
    explicit FileIncluder(std::filesystem::path root) : root_(std::move(root)) {}
    IncludeResult* includeLocal(const char* header, const char* includer, size_t) override {
        for (const auto& dir : {std::filesystem::path(includer).parent_path(), root_}) {
            auto candidate = (dir / header).lexically_normal();
            auto text = std::make_unique<std::string>();
            if (readText(candidate.string(), *text)) {
                auto* result = new IncludeResult(candidate.string(), text->data(), text->size(), text.get());
                text.release();
                return result;
            }
        }
        return nullptr;
    }
    IncludeResult* includeSystem(const char* header, const char* includer, size_t depth) override {
        return includeLocal(header, includer, depth);
    }
    void releaseInclude(IncludeResult* result) override {
        if (!result) return;
        delete static_cast<std::string*>(result->userData);
        delete result;
    }

  private:
    std::filesystem::path root_;
};

} // namespace

void initializeCompiler() {
    static std::once_flag once;
    std::call_once(once, [] { glslang::InitializeProcess(); });
}

std::string tidyCompilerLog(const std::string& log) {
    std::stringstream in(log), out;
    std::string line;
    static const std::regex located(R"(^(?:ERROR|WARNING): (.+?):(\d+): (.*)$)");
    static const std::regex plain(R"(^ERROR: (.*)$)");
    std::smatch m;
    while (std::getline(in, line)) {
        // A student's `#error` can make a line of a megabyte; libstdc++'s regex recurses per character.
        if (line.size() > 2000) line = line.substr(0, 2000) + " ...";
        if (std::regex_match(line, m, located)) {
            if (m[3].str().find("compilation terminated") == std::string::npos)
                out << m[1] << ":" << m[2] << ": " << std::regex_replace(m[3].str(), std::regex(" +$"), "")
                    << "\n";
        } else if (std::regex_match(line, m, plain) &&
                   line.find("compilation terminated") == std::string::npos &&
                   line.find("compilation errors") == std::string::npos)
            out << m[1] << "\n";
    }
    std::string s = out.str();
    return s.empty() && !log.empty() ? log : s;
}

namespace {

EShLanguage language(ShaderStage stage) {
    return stage == ShaderStage::Vertex ? EShLangVertex : EShLangFragment;
}

struct Parsed {
    std::unique_ptr<glslang::TShader> shader;
    std::unique_ptr<glslang::TProgram> program;
    std::string errors;
};

Parsed parseAndLink(const ShaderSource& source) {
    initializeCompiler();
    Parsed p;
    std::string text;
    if (!readText(source.path, text)) {
        p.errors = source.path + ": cannot be read\n";
        return p;
    }
    EShLanguage lang = language(source.stage);
    p.shader = std::make_unique<glslang::TShader>(lang);
    const char* strings[] = {text.c_str()};
    const char* names[] = {source.path.c_str()};
    p.shader->setStringsWithLengthsAndNames(strings, nullptr, names, 1);
    p.shader->setPreamble(source.defines.c_str());
    p.shader->setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
    p.shader->setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_3);
    p.shader->setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_6);
    FileIncluder includer(std::filesystem::path(source.path).parent_path());
    auto messages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);
    if (!p.shader->parse(GetDefaultResources(), 450, false, messages, includer)) {
        p.errors = tidyCompilerLog(p.shader->getInfoLog());
        return p;
    }
    p.program = std::make_unique<glslang::TProgram>();
    p.program->addShader(p.shader.get());
    if (!p.program->link(messages)) p.errors = tidyCompilerLog(p.program->getInfoLog());
    return p;
}

} // namespace

CompiledShader compileShader(const ShaderSource& source) {
    CompiledShader out;
    Parsed p = parseAndLink(source);
    if (!p.errors.empty()) {
        out.errors = p.errors;
        return out;
    }
    glslang::SpvOptions options;
    options.generateDebugInfo = false;
    options.validate = true;
    spv::SpvBuildLogger logger;
    glslang::GlslangToSpv(*p.program->getIntermediate(language(source.stage)), out.spirv, &logger, &options);
    std::string messages = logger.getAllMessages();
    if (out.spirv.empty()) out.errors = source.path + ": SPIR-V generation failed: " + messages;
    return out;
}

std::vector<ReflectedMember> reflectUniforms(const ShaderSource& source) {
    Parsed p = parseAndLink(source);
    std::vector<ReflectedMember> members;
    if (!p.errors.empty() || !p.program->buildReflection(EShReflectionAllBlockVariables)) return members;
    for (int i = 0; i < p.program->getNumUniformVariables(); ++i) {
        const glslang::TObjectReflection& u = p.program->getUniform(i);
        members.push_back({u.name, u.offset});
    }
    return members;
}

ReflectedInterface reflectInterface(const ShaderSource& source) {
    Parsed p = parseAndLink(source);
    ReflectedInterface out;
    if (!p.errors.empty() ||
        !p.program->buildReflection(EShReflectionAllBlockVariables | EShReflectionAllIOVariables))
        return out;
    // glslang lists buffer blocks among the uniform blocks too; the qualifier says which is which.
    for (int i = 0; i < p.program->getNumUniformBlocks(); ++i) {
        const glslang::TObjectReflection& b = p.program->getUniformBlock(i);
        bool storage = b.getType() && b.getType()->getQualifier().storage == glslang::EvqBuffer;
        int set = b.getType() && b.getType()->getQualifier().hasSet()
                      ? int(b.getType()->getQualifier().layoutSet)
                      : 0;
        out.bindings.push_back({b.name, b.getBinding(), storage, false, set});
    }
    for (int i = 0; i < p.program->getNumUniformVariables(); ++i) {
        const glslang::TObjectReflection& u = p.program->getUniform(i);
        const glslang::TType* type = u.getType();
        if (!type || type->getBasicType() != glslang::EbtSampler) continue;
        int set = type->getQualifier().hasSet() ? int(type->getQualifier().layoutSet) : 0;
        out.bindings.push_back({u.name, u.getBinding(), false, true, set});
    }
    if (source.stage == ShaderStage::Vertex)
        for (int i = 0; i < p.program->getNumPipeInputs(); ++i) {
            const glslang::TObjectReflection& in = p.program->getPipeInput(i);
            if (in.name.rfind("gl_", 0) == 0) continue;
            out.inputs.push_back({in.name,
                                  in.getType() ? int(in.getType()->getQualifier().layoutLocation) : -1,
                                  in.glDefineType});
        }
    return out;
}

} // namespace pl
