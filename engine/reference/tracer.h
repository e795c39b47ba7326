#pragma once
// The reference's ray tracer: one ray through a pixel's center, the nearest hit through a BVH, the surfaces
// front to back (masked texels let the ray through, blended ones pass on part of the light), each shaded with
// the variant's interpolation and the formula of formula.h. renderReference traces every pixel with it;
// explainReferencePixel traces one and keeps every term (docs/lighting.md, "Explaining a pixel").
#include "core/shading.h"
#include "reference/bvh.h"
#include "reference/formula.h"
#include "scene/scene.h"

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace pl {

struct ReferenceOptions {
    bool analytic = false; // intersect the true spheres of extras.phong.analytic instead of their meshes
    unsigned threads = 0;  // 0: one per hardware thread
    bool hits = false;     // keep each pixel's hit (ReferenceFrame::hits)
};

// One surface a pixel's ray met and shaded, term by term. Every color is the surface's own, before the
// weight its layer has in the pixel: emissive + ambient + unlit + the lights' diffuse and specular is its
// color, `weight` times that its share of the pixel.
struct SurfaceExplanation {
    uint32_t triangle = 0, draw = 0, material = 0;
    std::string materialName;
    bool backFace = false, analyticSphere = false;
    double weight = 1.0; // the share of the pixel: what the layers in front let through, times alpha
    double alpha = 1.0;
    // The variant's interpolation weights of the triangle's three vertices, and what they give; beside them
    // the perspective-correct (smooth) ones, the lab's point about qualifiers.
    glm::dvec3 weights{0.0}, smoothWeights{0.0};
    glm::dvec3 position{0.0}, smoothPosition{0.0};
    glm::dvec3 interpolatedNormal{0.0}, smoothNormal{0.0}; // as interpolated, before normalizing
    glm::dvec3 normal{0.0};                                // renormalized (flipped on a back face, mapped)
    glm::dvec3 view{0.0};                                  // unit, from the surface to the eye
    glm::dvec3 emissive{0.0}, ambient{0.0}, unlit{0.0};
    std::vector<LightTerm> lights;
    // Per-vertex lighting: each light's terms at the three corners, which the pixel interpolates (the light's
    // scalars above are those interpolated with `weights`; lum then is the share of lit corners).
    bool perVertex = false;
    std::vector<std::vector<LightTerm>> cornerLights; // [corner][light]
};

struct PixelExplanation {
    uint32_t x = 0, y = 0;
    std::vector<SurfaceExplanation> surfaces; // front to back; the last opaque one ends the ray
    glm::dvec3 background{0.0};               // the background's share: what the surfaces let through
    glm::dvec3 color{0.0};                    // the reference's pixel: the surfaces' shares plus background
    uint32_t id = 0;                          // the triangle id the pixel gets (kBackgroundId: none)
};

class Tracer {
  public:
    Tracer(const Scene& scene, const FrameSettings& settings, const ReferenceOptions& options);

    struct Pixel {
        glm::dvec3 color{0.0}, allowance{0.0};
        uint32_t id = 0;
        glm::dvec2 hit{0.0}; // the opaque hit's barycentrics (ReferenceOptions::hits)
    };
    // `stack` is the caller's traversal stack, one per thread; with `explanation`, every term is kept there.
    Pixel trace(uint32_t x, uint32_t y, std::vector<uint32_t>& stack,
                PixelExplanation* explanation = nullptr) const;

  private:
    struct Hit {
        double t = INFINITY;
        uint32_t triangle = UINT32_MAX;
        double u = 0, v = 0; // barycentrics of vertices 1 and 2 along the ray (perspective-correct)
    };
    struct Layer {
        glm::dvec3 color, allowance;
        double alpha;
    };
    // A material's texels at a hit (1 where it has no such map), each color's spread over the pixel's
    // footprint beside it (the allowance).
    struct Texels {
        glm::dvec4 base{1.0}, baseSpread{0.0}, emissiveSpread{0.0}, occlusionSpread{0.0}, specularSpread{0.0},
            ambientSpread{0.0};
        glm::dvec3 emissive{1.0}, specular{1.0}, ambient{1.0};
        double occlusion = 1.0;
        glm::dvec3 normal{0.0, 0.0, 1.0};
        bool ambientMapped = false, normalMapped = false;
    };

    const Material& materialOf(uint32_t triangle) const;
    const glm::dvec3& corner(uint32_t triangle, int k) const;
    void ray(double px, double py, glm::dvec3& origin, glm::dvec3& dir) const;
    glm::dvec3 homogeneous(const glm::dvec3& p) const;
    glm::dvec3 weightsAt(uint32_t triangle, double px, double py) const;
    glm::dvec2 uvAt(uint32_t triangle, const glm::dvec3& weights) const;
    double lodAt(uint32_t triangle, uint32_t x, uint32_t y, const SceneTexture& texture) const;
    Hit nearestHit(const glm::dvec3& origin, const glm::dvec3& dir, const Hit& after,
                   std::vector<uint32_t>& stack) const;
    glm::dvec3 mappedNormal(uint32_t triangle, uint32_t x, uint32_t y, glm::dvec3 N, glm::dvec3 texel,
                            double scale, const glm::dvec4& tangent) const;
    Texels sampleMaterial(const Material& m, uint32_t triangle, const glm::dvec3& weights, uint32_t x,
                          uint32_t y) const;
    Layer shadeHit(const Hit& hit, const glm::dvec3& dir, uint32_t x, uint32_t y,
                   SurfaceExplanation* explanation) const;
    const AnalyticSphere* nearestSphere(const glm::dvec3& origin, const glm::dvec3& dir, double& t) const;
    void perCornerLighting();

    const Scene& scene;
    const FrameSettings settings;
    const ReferenceOptions options;
    double aspect, tanHalf;
    std::vector<uint32_t> drawOf; // per triangle
    Bvh bvh;
    // Per-corner lighting for Gouraud shading, front and back, in its parts (perCornerLighting).
    std::vector<ShadeParts> litFront, litBack;
};

} // namespace pl
