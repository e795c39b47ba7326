#pragma once
// The one vertex format: the struct the host fills and the vertex-input state that describes it to a
// pipeline, side by side, with the locations shaders/scene.vert reads (PL_ATTRIBUTE_* in shared_types.h).
// tests/test_layout.cpp checks the locations and formats against the vertex shader by reflection.
#include "../../shaders/shared_types.h"

#include <vulkan/vulkan.h>

#include <array>
#include <cstddef>

namespace pl {

// Binding 0, every scene: the geometry. Each triangle's face normal is not here but in a storage buffer read
// by gl_PrimitiveID (shaders/interface.glsl), so that vertices can be shared among triangles.
struct Vertex {
    float position[3]; // world, less the renderer's worldOffset
    float normal[3];   // world; zero where the file's normal was zero
};

// Binding 1, what textures need. A scene without textures binds one zero SurfaceVertex with stride 0 (the
// stride is dynamic state), so its vertices cost 24 bytes, not 48.
struct SurfaceVertex {
    float texCoord[2]; // the set the material's textures use, transformed
    float tangent[4];  // the file's TANGENT in world space, w the bitangent's sign; 0: none
};

// Binding 2: COLOR_0 rgb. A scene whose vertices are all white (Scene::colors empty) binds one white
// ColorVertex with stride 0: 12 bytes a vertex saved.
struct ColorVertex {
    float color[3];
};

constexpr std::array<VkVertexInputAttributeDescription, 5> kVertexAttributes = {{
    {PL_ATTRIBUTE_POSITION, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
    {PL_ATTRIBUTE_NORMAL, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
    {PL_ATTRIBUTE_COLOR, 2, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ColorVertex, color)},
    {PL_ATTRIBUTE_TEXCOORD, 1, VK_FORMAT_R32G32_SFLOAT, offsetof(SurfaceVertex, texCoord)},
    {PL_ATTRIBUTE_TANGENT, 1, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(SurfaceVertex, tangent)},
}};

constexpr std::array<VkVertexInputBindingDescription, 3> kVertexBindings = {{
    {0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX},
    {1, sizeof(SurfaceVertex), VK_VERTEX_INPUT_RATE_VERTEX}, // its stride is set when it is bound
    {2, sizeof(ColorVertex), VK_VERTEX_INPUT_RATE_VERTEX},   // the same
}};

// The size of one element of each binding, as bound when it is per vertex.
constexpr size_t kVertexBindingBytes[3] = {sizeof(Vertex), sizeof(SurfaceVertex), sizeof(ColorVertex)};

} // namespace pl
