#include "helpers.h"
#include "shaderc/shader_variants.h"

#include <gtest/gtest.h>

namespace {

using namespace pl;

TEST(ShaderCompiler, EveryVariantCompilesFromTheOneSource) {
    for (const ShaderKey& key : allShaderKeys()) {
        CompiledShader c = compileShader(shaderSource(test::sourcePath("shaders"), key));
        EXPECT_TRUE(c.ok()) << shaderModuleName(key) << ": " << c.errors;
        EXPECT_GT(c.spirv.size(), 100u);
        EXPECT_EQ(c.spirv[0], 0x07230203u); // SPIR-V magic
    }
}

TEST(ShaderCompiler, EmbeddedModulesMatchASourceCompile) {
    ShaderKey key{ShaderStage::Fragment, Interp::Flat, Lighting::Fragment};
    const EmbeddedSpirv* embedded = findEmbeddedSpirv(shaderModuleName(key));
    ASSERT_NE(embedded, nullptr);
    CompiledShader c = compileShader(shaderSource(test::sourcePath("shaders"), key));
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(std::vector<uint32_t>(embedded->words, embedded->words + embedded->wordCount), c.spirv);
}

TEST(ShaderCompiler, ErrorsReadFileLineMessage) {
    auto dir = test::tempDir("shader-error");
    test::writeFile(dir / "helper.glsl", "float helper() {\n  return undefinedThing;\n}\n");
    test::writeFile(
        dir / "broken.frag",
        "#version 450\n#extension GL_GOOGLE_include_directive : require\n#include \"helper.glsl\"\n"
        "layout(location = 0) out vec4 c;\nvoid main() { c = vec4(helper()); }\n");
    CompiledShader c = compileShader({(dir / "broken.frag").string(), ShaderStage::Fragment, ""});
    ASSERT_FALSE(c.ok());
    // The error names the included file and its line, in the file:line: message form editors jump to.
    std::string expected = (dir / "helper.glsl").string() + ":2: ";
    EXPECT_NE(c.errors.find(expected), std::string::npos) << c.errors;
    EXPECT_NE(c.errors.find("undefinedThing"), std::string::npos) << c.errors;
    EXPECT_EQ(c.errors.find("ERROR:"), std::string::npos) << c.errors;
}

TEST(ShaderCompiler, MissingFileIsAnError) {
    CompiledShader c = compileShader({"/nonexistent/x.frag", ShaderStage::Fragment, ""});
    EXPECT_FALSE(c.ok());
    EXPECT_NE(c.errors.find("/nonexistent/x.frag"), std::string::npos);
}

} // namespace
