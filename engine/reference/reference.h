#pragma once
// The CPU reference renderer: the oracle the GPU is checked against. Double precision, one ray through each
// pixel center, nearest hit through a BVH (tracer.h), and the lighting formula of docs/lighting.md written
// out again (formula.h), on purpose apart from the GLSL, so that a slip in one cannot hide in the other.
#include "core/image.h"
#include "core/shading.h"
#include "reference/formula.h"
#include "reference/tracer.h"
#include "scene/scene.h"

#include <vector>

namespace pl {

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

// The reference's pixel (x from the left, y from the top) with every term that makes it: the pixel of
// renderReference's frame, taken apart. Throws pl::Error for a pixel outside the frame.
PixelExplanation explainReferencePixel(const Scene& scene, const FrameSettings& settings, uint32_t x,
                                       uint32_t y, const ReferenceOptions& options = {});

} // namespace pl
