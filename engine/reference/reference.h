#pragma once
// The CPU reference renderer: the oracle the GPU is checked against. Double precision, one ray through each
// pixel center, nearest hit through a BVH, and the lighting formula of docs/lighting.md written out again
// here, on purpose apart from the GLSL, so that a slip in one cannot hide in the other.
#include "core/image.h"
#include "scene/scene.h"
#include "core/shading.h"

#include <vector>

namespace pl {

struct ReferenceOptions {
    bool analytic = false; // intersect the true spheres of extras.phong.analytic instead of their meshes
    unsigned threads = 0;  // 0: one per hardware thread
    bool hits = false;     // keep each pixel's hit (ReferenceFrame::hits)
};

struct ReferenceFrame {
    Image color;
    std::vector<uint32_t> ids; // per pixel: triangle + 1, kBackgroundId, or an analytic sphere's
    // Per channel, for scenes with textures (empty otherwise): how much the color may move when the level of
    // detail is snapped to the 1/16 that Vulkan lets a device blend mip levels with (mipmapPrecisionBits is
    // at least 4), the room a correct GPU has where a texture is minified (docs/images.md).
    std::vector<float> allowance;
    // With ReferenceOptions::hits, per pixel: where the ray meets the triangle that names it, as the
    // barycentric weights (u, v) of its vertices 1 and 2 (perspective-correct, along the ray).
    std::vector<glm::dvec2> hits;
};

ReferenceFrame renderReference(const Scene& scene, const FrameSettings& settings,
                               const ReferenceOptions& options = {});

// The formula of docs/lighting.md at one point, in double. Exposed for unit tests.
struct ShadePoint {
    glm::dvec3 position, normal, eye;
    glm::dvec3 vertexColor{1.0};
};
// The formula in the parts textures treat differently (docs/scenes.md, "Textures"): Ke, which an emissive
// texel multiplies; ambient = Ia Ka, which an occlusion texel scales; lit = sum f I Kd max(N.L, 0), which a
// base color texel multiplies with the ambient; and the specular sum. An unlit material's lit part is its Kd,
// with none of the others.
struct ShadeParts {
    glm::dvec3 emission{0.0}, ambient{0.0}, lit{0.0}, specular{0.0};
};
ShadeParts shadeReferenceParts(const Scene& scene, const Material& material, const ShadePoint& point,
                               Specular specular);
// Their sum: the color of an untextured point.
glm::dvec3 shadeReference(const Scene& scene, const Material& material, const ShadePoint& point,
                          Specular specular);

} // namespace pl
