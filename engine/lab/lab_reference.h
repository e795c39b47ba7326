#pragma once
// The lab's formula on the CPU, in double (docs/lab-shaders.md): the oracle `phonglab grade` holds a
// solution's frames against. The lab's formula is not phonglab's own (docs/lighting.md): a color times
// scalar coefficients, one light, and the interpretations the lab text leaves open. It also makes, on
// purpose, each mistake students are known to make, so that a frame that fails can be told which it looks
// like. Visibility comes from the reference renderer (reference.h), so only the shading is written here.
#include "core/image.h"
#include "lab/lab_uniforms.h"
#include "reference/reference.h"
#include "scene/scene.h"
#include "core/shading.h"

#include <string>
#include <vector>

namespace pl {

// What the lab text allows (docs/lab-shaders.md, "What counts as correct").
enum class LabAmbient { ObjectColor, KdObjectColor };     // 0.25 * object_color, or 0.25 * kd * object_color
enum class LabAttenuation { None, InverseSquare, Scene }; // 1, 1 / d^2, or 1 / (kc + kl d + kq d^2)
struct LabInterpretation {
    LabAmbient ambient = LabAmbient::ObjectColor;
    LabAttenuation attenuation = LabAttenuation::Scene;
    Specular specular = Specular::Blinn;
    // The light's color times its intensity, or the lab's white light at 1 (the lab has no light color; a
    // scene whose light is not white at 1 lets a solution leave it out).
    bool whiteLight = false;
};
// The twelve, and where `light` is not white at 1, the twelve again with the lab's white light.
std::vector<LabInterpretation> labInterpretations(const Light& light);
// In words; with `rgb`, as the bonus's full RGB model reads it (its ambient is K_a I_a, none of the lab's
// readings).
std::string describe(const LabInterpretation& interpretation, bool rgb = false);

enum class LabMistake {
    None,
    NoLumGate,          // specular where the light is behind the surface
    LinearFalloff,      // the spot's falloff not squared
    DegreesToCos,       // cos() given the cut-off in degrees
    ConeInverted,       // lit outside the cone instead of inside
    UnnormalizedNormal, // the interpolated normal used without normalize() per fragment
    PerVertex,          // the formula evaluated per vertex and interpolated (Gouraud)
    LightToSurface,     // L pointing from the light to the surface
    AttenuationAdded,   // attenuation added to the light instead of multiplying it
    // The bonus's (the full RGB model), judged only for solutions that declare its constants:
    EmissiveLeftOut,   // no K_e
    AmbientFromSource, // the ambient term lit by the source: K_a I instead of K_a I_a
    KaReplacedByKd,    // K_d where K_a belongs: K_d I_a
    ObjectColorKept,   // object_color still multiplied in
};
struct LabMistakeInfo {
    LabMistake mistake;
    const char* name;   // short, for tables
    const char* cause;  // the sentence a report gives
    bool bonus = false; // a mistake of the bonus's RGB model only
};
const std::vector<LabMistakeInfo>& labMistakes(); // every mistake but None

// Which triangle each pixel shows and where: computed once per scene, camera and size, shared by every state.
struct LabGeometry {
    uint32_t width = 0, height = 0;
    std::vector<uint32_t> ids;    // triangle + 1, or kBackgroundId
    std::vector<glm::dvec2> hits; // the hit's barycentrics (reference.h)
    std::vector<uint32_t> drawOf; // per triangle: its draw
};
LabGeometry labGeometry(const Scene& scene, uint32_t width, uint32_t height);
// The geometry of one pixel the reference traced (explainReferencePixel), as a 1x1 frame: its pixel 0,0 is
// that pixel, for labPixelTerms (the viewer's pinned pixel).
LabGeometry labGeometryOfPixel(const Scene& scene, const PixelExplanation& pixel);

// One frame of the lab's formula per interpretation, background black as the GPU's clear: one pass over the
// pixels, the point's terms shared by the interpretations. With `rgb`, the bonus's full RGB model instead:
// K_e + K_a I_a + f_att f_spot I (K_d max(N.L, 0) + K_s spec), with no object_color (the interpretations'
// attenuation, specular model and white light still apply; their ambient reading does not).
std::vector<Image> renderLabReferences(const Scene& scene, const LabGeometry& geometry,
                                       const LabFrameState& frame,
                                       const std::vector<LabInterpretation>& interpretations,
                                       LabMistake mistake = LabMistake::None, bool rgb = false);

// The lab's formula at one pixel term by term, for a report's worst pixel (docs/lab-shaders.md, "Asking a
// pixel why"): ambient, diffuse and specular, each with object_color and the light's intensity in it, so that
// they add up to the pixel's reference. Under LabMistake::PerVertex, the corners' terms interpolated.
struct LabPixelTerms {
    bool hit = false;
    glm::dvec3 position{0.0}, normal{0.0};
    double nDotL = 0, distance = 0, attenuation = 1, spot = 1;
    bool lum = false;
    glm::dvec3 emissive{0.0}, ambient{0.0}, diffuse{0.0}, specular{0.0};
    glm::dvec3 total() const { return emissive + ambient + diffuse + specular; }
};
LabPixelTerms labPixelTerms(const Scene& scene, const LabGeometry& geometry, const LabFrameState& frame,
                            const LabInterpretation& interpretation, uint32_t x, uint32_t y,
                            LabMistake mistake = LabMistake::None, bool rgb = false);

} // namespace pl
