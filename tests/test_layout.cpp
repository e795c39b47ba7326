// The host structs in shaders/shared_types.h must match the GLSL blocks byte for byte. This asks the compiler
// (glslang's reflection of the real shaders) for every member's offset, rather than trusting static_assert.
#include "helpers.h"
#include "render/effects.h"
#include "render/material_textures.h"
#include "render/pipelines.h"
#include "render/renderer.h"
#include "shaderc/shader_variants.h"
#include "render/vertex_format.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <fstream>
#include <map>
#include <set>
#include <regex>
#include <sstream>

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
            {"material.maps", offsetof(gpu::MaterialPush, maps)},
            {"material.draw", offsetof(gpu::MaterialPush, draw)},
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

// Set 0 is declared once (kSetBindings); every block a stage declares has the binding and kind it says.
TEST(Layout, DescriptorBindingsMatchTheShadersByReflection) {
    const std::map<std::string, uint32_t> blocks = {{"FrameBlock", PL_BINDING_FRAME},
                                                    {"LightBlock", PL_BINDING_LIGHTS},
                                                    {"LightListBlock", PL_BINDING_LIGHT_LISTS},
                                                    {"DiagnosticsBlock", PL_BINDING_DIAGNOSTICS},
                                                    {"FaceNormalBlock", PL_BINDING_FACE_NORMALS},
                                                    {"SceneTriangleBlock", PL_BINDING_SCENE_TRIANGLES}};
    std::map<std::string, uint32_t> samplers; // set 1: the material textures' table
    for (const MaterialTexture& t : kMaterialTextures)
        samplers[t.sampler] = t.binding;
    for (auto [stage, lighting] : {std::pair{ShaderStage::Vertex, Lighting::Vertex},
                                   std::pair{ShaderStage::Fragment, Lighting::Fragment}}) {
        ReflectedInterface in =
            reflectInterface(shaderSource(test::sourcePath("shaders"), {stage, Interp::Smooth, lighting}));
        size_t seen = 0;
        for (const ReflectedBinding& b : in.bindings) {
            if (b.block == "MaterialBlock") continue; // push constants
            if (b.sampler) {                          // set 1, per material
                ASSERT_TRUE(samplers.count(b.block)) << b.block << " is not in kMaterialTextures";
                EXPECT_EQ(b.set, 1) << b.block;
                uint32_t binding = samplers.at(b.block);
                ASSERT_LT(binding, kMaterialSetBindings.size());
                EXPECT_EQ(b.binding, int(binding)) << b.block;
                EXPECT_EQ(kMaterialSetBindings[binding].type, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER);
                ++seen;
                continue;
            }
            EXPECT_EQ(b.set, 0) << b.block;
            ASSERT_TRUE(blocks.count(b.block)) << b.block << " is not in kSetBindings";
            uint32_t binding = blocks.at(b.block);
            ASSERT_LT(binding, kSetBindings.size());
            EXPECT_EQ(b.binding, int(binding)) << b.block;
            EXPECT_EQ(kSetBindings[binding].binding, binding) << "kSetBindings is indexed by binding";
            EXPECT_EQ(kSetBindings[binding].type,
                      b.storage ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER : VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER)
                << b.block;
            ++seen;
        }
        EXPECT_GE(seen, 3u) << "reflection found too few blocks";
    }
}

// The vertex format is described once (engine/render/vertex_format.h); the vertex shader reads each attribute
// at that location, with that type.
TEST(Layout, VertexInputsMatchTheVertexFormatByReflection) {
    ReflectedInterface in = reflectInterface(
        shaderSource(test::sourcePath("shaders"), {ShaderStage::Vertex, Interp::Smooth, Lighting::Fragment}));
    ASSERT_EQ(in.inputs.size(), kVertexAttributes.size());
    for (const ReflectedInput& input : in.inputs) {
        bool found = false;
        for (const VkVertexInputAttributeDescription& a : kVertexAttributes)
            if (int(a.location) == input.location) {
                found = true;
                // GL_FLOAT_VEC2, VEC3 and VEC4 (0x8B50..0x8B52), as 32-bit floats.
                const int components = a.format == VK_FORMAT_R32G32_SFLOAT         ? 2
                                       : a.format == VK_FORMAT_R32G32B32_SFLOAT    ? 3
                                       : a.format == VK_FORMAT_R32G32B32A32_SFLOAT ? 4
                                                                                   : 0;
                EXPECT_NE(components, 0) << input.name;
                EXPECT_EQ(input.glType, 0x8B50 + components - 2)
                    << input.name << ": another type than the format";
                ASSERT_LT(a.binding, kVertexBindings.size()) << input.name;
                EXPECT_LE(a.offset + 4u * uint32_t(components), kVertexBindingBytes[a.binding]) << input.name;
            }
        EXPECT_TRUE(found) << input.name << " at location " << input.location << " has no attribute";
    }
}

// The host's specialization list names each constant_id of interface.glsl once, in order, with its type's
// size: the GLSL declarations are read from the file itself.
TEST(Layout, SpecializationEntriesMatchTheConstantIds) {
    std::ifstream file(test::sourcePath("shaders/interface.glsl"));
    std::stringstream text;
    text << file.rdbuf();
    const std::map<std::string, uint32_t> ids = {{"PL_CONSTANT_SPECIALIZED", PL_CONSTANT_SPECIALIZED},
                                                 {"PL_CONSTANT_LIGHT_COUNT", PL_CONSTANT_LIGHT_COUNT},
                                                 {"PL_CONSTANT_EFFECTS", PL_CONSTANT_EFFECTS},
                                                 {"PL_CONSTANT_WRITE_IDS", PL_CONSTANT_WRITE_IDS},
                                                 {"PL_CONSTANT_SPECULAR", PL_CONSTANT_SPECULAR}};
    std::regex declaration(R"(layout\(constant_id = (\w+)\) const (bool|int) (\w+))");
    std::string glsl = text.str();
    size_t count = 0;
    for (auto it = std::sregex_iterator(glsl.begin(), glsl.end(), declaration); it != std::sregex_iterator();
         ++it) {
        std::string id = (*it)[1], type = (*it)[2];
        ASSERT_TRUE(ids.count(id)) << id << " is not a PL_CONSTANT_* of shared_types.h";
        uint32_t n = ids.at(id);
        ASSERT_LT(n, kSpecializationEntries.size()) << id;
        EXPECT_EQ(kSpecializationEntries[n].constantID, n) << id;
        EXPECT_EQ(kSpecializationEntries[n].size, 4u) << id << ": bool and int are 32 bits";
        EXPECT_LE(kSpecializationEntries[n].offset + 4, sizeof(SpecializationConstants)) << id;
        ++count;
    }
    EXPECT_EQ(count, kSpecializationEntries.size()) << "a constant_id without a host entry, or the reverse";
}

} // namespace

// PL_EFFECT_ALL is every switch up to PL_EFFECT_LAST, and each has one name for `info` (effects.cpp).
TEST(Layout, EveryEffectSwitchIsNamedOnce) {
    uint32_t named = 0;
    for (const EffectName& n : effectNames()) {
        EXPECT_EQ(n.bit & (n.bit - 1), 0u) << n.name << " is not one bit";
        EXPECT_EQ(named & n.bit, 0u) << n.name << " is named twice";
        named |= n.bit;
    }
    EXPECT_EQ(named, uint32_t(PL_EFFECT_ALL));
}

// Every material texture of the table has a binding of its own in set 1 and a Material field of its own.
TEST(Layout, MaterialTexturesHaveABindingEach) {
    std::set<uint32_t> bindings;
    for (const MaterialTexture& t : kMaterialTextures)
        EXPECT_TRUE(bindings.insert(t.binding).second) << t.sampler;
    EXPECT_EQ(bindings.size(), kMaterialSetBindings.size());
    EXPECT_EQ(*bindings.rbegin() + 1, kMaterialSetBindings.size()) << "set 1's bindings are 0, 1, 2, ...";
}
