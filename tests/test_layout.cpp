// The host structs in shaders/shared_types.h must match the GLSL blocks byte for byte. This asks the compiler
// (glslang's reflection of the real shaders) for every member's offset, rather than trusting static_assert.
#include "helpers.h"
#include "renderer.h"
#include "shader_variants.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <map>

namespace {

using namespace pl;

std::map<std::string, int> reflected(ShaderStage stage, Lighting lighting) {
    std::map<std::string, int> out;
    for (const ReflectedMember& m :
         reflectUniforms(shaderSource(test::sourcePath("shaders"), {stage, Interp::Smooth, lighting})))
        out[m.name] = m.offset;
    return out;
}

TEST(Layout, HostStructsMatchGlslOffsetsByReflection) {
    // Vertex lighting reads every block member in the vertex stage, fragment lighting in the fragment stage.
    for (auto [stage, lighting] : {std::pair{ShaderStage::Vertex, Lighting::Vertex},
                                   std::pair{ShaderStage::Fragment, Lighting::Fragment}}) {
        auto offsets = reflected(stage, lighting);
        ASSERT_FALSE(offsets.empty()) << "reflection returned nothing";
        std::map<std::string, size_t> expected = {
            {"frame.viewProj", offsetof(gpu::FrameData, viewProj)},
            {"frame.camera", offsetof(gpu::FrameData, camera)},
            {"frame.ambient", offsetof(gpu::FrameData, ambient)},
            {"frame.options", offsetof(gpu::FrameData, options)},
            {"material.emissive", offsetof(gpu::MaterialPush, emissive)},
            {"material.ambient", offsetof(gpu::MaterialPush, ambient)},
            {"material.diffuse", offsetof(gpu::MaterialPush, diffuse)},
            {"material.specular", offsetof(gpu::MaterialPush, specular)},
            {"material.flags", offsetof(gpu::MaterialPush, flags)},
            {"lights[0].position", offsetof(gpu::LightData, position)},
            {"lights[0].direction", offsetof(gpu::LightData, direction)},
            {"lights[0].intensity", offsetof(gpu::LightData, intensity)},
            {"lights[0].attenuation", offsetof(gpu::LightData, attenuation)},
        };
        for (const auto& [name, offset] : expected) {
            ASSERT_TRUE(offsets.count(name)) << name << " not reflected";
            EXPECT_EQ(offsets[name], int(offset)) << name;
        }
        // The array stride: the second element starts one host struct later.
        if (offsets.count("lights[1].position")) {
            EXPECT_EQ(offsets["lights[1].position"], int(sizeof(gpu::LightData)));
        }
    }
}

TEST(Layout, LightBlockFitsTheMinimumUniformRange) {
    // 16384 bytes is the smallest maxUniformBufferRange Vulkan allows: 256 lights fit on every device.
    EXPECT_LE(sizeof(gpu::LightData) * PL_MAX_LIGHTS, 16384u);
    EXPECT_GE(PL_MAX_LIGHTS, 256);
    EXPECT_LE(sizeof(gpu::MaterialPush), 128u);
}

} // namespace
