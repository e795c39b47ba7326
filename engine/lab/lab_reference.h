#pragma once
// The lab's formula on the CPU, in double (docs/lab-shaders.md): the oracle `phonglab grade` holds a
// solution's frames against. The lab's formula is not phonglab's own (docs/lighting.md): a color times
// scalar coefficients, the lab's light (and any extra ones a solution declares), and the readings the lab
// text leaves open. It also makes, on purpose, each mistake students are known to make, so that a frame that
// fails can be told which it looks like. Visibility comes from the reference renderer (reference.h), so only
// the shading is written here.
#include "core/image.h"
#include "core/shading.h"
#include "lab/lab_uniforms.h"
#include "reference/reference.h"
#include "scene/scene.h"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace pl {

// What the lab text allows (docs/lab-shaders.md, "What counts as correct").
enum class LabAmbient { ObjectColor, KdObjectColor }; // a * object_color, or a * kd * object_color
enum class LabAttenuation {
    None,          // 1
    InverseSquare, // 1 / d^2
    Scene,         // 1 / (kc + kl d + kq d^2), the scene light's constants
    ClampedSquare, // 1 / max(d^2, 1)
    Custom,        // 1 / (kc + kl d + kq d^2) with the solution's own constants, found from its frame
};
struct LabInterpretation {
    LabAmbient ambient = LabAmbient::ObjectColor;
    // The solution's ambient constant over the scene's (lab08's 0.25): 1 is the lab's own.
    double ambientScale = 1.0;
    LabAttenuation attenuation = LabAttenuation::Scene;
    glm::dvec3 custom{1.0, 0.0, 1.0}; // kc, kl, kq of a Custom attenuation
    // Whether the distance attenuation also applies in spot mode: the lab's own code drops it there.
    bool spotAttenuation = true;
    Specular specular = Specular::Blinn;
    // The light's color times its intensity, or the lab's white light at 1 (the lab has no light color; a
    // scene whose light is not white at 1 lets a solution leave it out).
    bool whiteLight = false;
    bool operator==(const LabInterpretation&) const = default;
};

// Readings found from a solution's own frame of the point light (fitLabReadings): its ambient constant and
// its attenuation's constants, where they are not the lab's.
struct LabFit {
    std::optional<double> ambientScale; // with `ambient`'s reading
    LabAmbient ambient = LabAmbient::ObjectColor;
    std::optional<glm::dvec3> blinnAttenuation, phongAttenuation; // (kc, kl, kq) under each specular model
};

// The readings the lab allows: ambient two ways, attenuation in five forms (Custom only where `fit` found
// one), kept or dropped in spot mode, Blinn or Phong; where `light` is not white at 1, all again with the
// lab's white light; with a fitted ambient constant, all again with it.
std::vector<LabInterpretation> labInterpretations(const Light& light, const LabFit& fit = {});
// A constant in a message: three significant digits.
std::string labNumber(double v);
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
    LightingDiscarded,  // the lighting computed and then not used: out_color = object_color
    SpecularMissing,    // the specular term never reaches the color
    NormalTranslated,   // the normal transformed as a point (w = 1): Model's translation leaks into it
    ReflectSignWrong,   // reflect(L, N) where reflect(-L, N) belongs (Phong)
    NoAmbientOutside,   // black outside the spot's cone: the ambient term only inside it
    LightUntinted,      // diffuse and specular not multiplied by object_color
    FalloffCubed,       // the spot's falloff to the power 3, not 2
    RadiansTwice,       // the cut-off converted to radians twice
    SpotFactorAdded,    // the spot's factor added to the light instead of multiplying it
    // Named from what the frames show, with no reference of their own:
    HardcodedLight,     // the frame does not change when the light moves
    HardcodedDirection, // nor when the spot turns
    HardcodedCutoff,    // nor when the cut-off changes
    HardcodedShininess, // nor when the shininess does
    Quantized,          // the light takes a few levels only (toon shading)
    ExtraLight,         // lit by a light the lab does not have
    OutputNotWritten,   // a varying the fragment shader reads that the vertex shader never writes
    // The bonus's (the full RGB model), judged only for solutions that declare its constants:
    EmissiveLeftOut,   // no K_e
    AmbientFromSource, // the ambient term lit by the source: K_a I instead of K_a I_a
    KaReplacedByKd,    // K_d where K_a belongs: K_d I_a
    ObjectColorKept,   // object_color still multiplied in
};
struct LabMistakeInfo {
    LabMistake mistake;
    const char* name;      // short, for tables
    const char* cause;     // the sentence a report gives
    bool bonus = false;    // a mistake of the bonus's RGB model only
    bool reference = true; // has a reference frame that makes it; else named from evidence only
};
const std::vector<LabMistakeInfo>& labMistakes(); // every mistake but None

// How far a frame is from a reference: a pixel is off when a channel differs by more than
// kLabAbsolute + kLabRelative * |reference|; a state passes while at most kLabShareOff of the pixels are.
constexpr double kLabAbsolute = 2e-3, kLabRelative = 1e-2, kLabShareOff = 1e-3;
inline bool labChannelOff(double frame, double reference) {
    const double e = std::isfinite(frame) ? std::abs(frame - reference) : INFINITY;
    return !(e <= kLabAbsolute + kLabRelative * std::abs(reference));
}
struct LabDifference {
    double shareOff = 0.0;  // of all pixels
    double maxError = 0.0;  // the largest channel difference
    double meanError = 0.0; // over every channel of every pixel (a non-finite value counts 1)
};
LabDifference labDifference(const Image& frame, const Image& reference);
inline bool labPasses(const LabDifference& d) {
    return d.shareOff <= kLabShareOff;
}

// Which triangle each pixel shows and where: computed once per scene, camera and size, shared by every state.
struct LabGeometry {
    uint32_t width = 0, height = 0;
    std::vector<uint32_t> ids;       // triangle + 1, or kBackgroundId
    std::vector<glm::dvec2> hits;    // the hit's barycentrics (reference.h)
    std::vector<uint32_t> drawOf;    // per triangle: its draw
    std::vector<glm::dvec3> centers; // per draw: its object space's origin, where Model translates it
};
LabGeometry labGeometry(const Scene& scene, uint32_t width, uint32_t height);
// The geometry of one pixel the reference traced (explainReferencePixel), as a 1x1 frame: its pixel 0,0 is
// that pixel, for labPixelTerms (the viewer's pinned pixel).
LabGeometry labGeometryOfPixel(const Scene& scene, const PixelExplanation& pixel);
// The center of a draw's bounds: the origin of its object space in the lab's vertices (lab_renderer.h).
glm::dvec3 labDrawCenter(const Scene& scene, const Draw& draw);

// The lab's formula in one interpretation, background black as the GPU's clear. With `rgb`, the bonus's full
// RGB model instead: K_e + K_a I_a + sum of f_att f_spot I (K_d max(N.L, 0) + K_s spec), with no object_color
// (the interpretation's attenuation, specular model and white light still apply; its ambient reading does
// not).
Image renderLabReference(const Scene& scene, const LabGeometry& geometry, const LabFrameState& frame,
                         const LabInterpretation& interpretation, LabMistake mistake = LabMistake::None,
                         bool rgb = false);
// How far `solution` is from the reference in each interpretation: one pass over the pixels, the point's
// terms shared by the interpretations, no reference image kept. With `step` > 1, over every step-th pixel of
// every step-th row only: a quick look that a full pass then confirms.
std::vector<LabDifference>
labReferenceDifferences(const Scene& scene, const LabGeometry& geometry, const LabFrameState& frame,
                        const std::vector<LabInterpretation>& interpretations, const Image& solution,
                        LabMistake mistake = LabMistake::None, bool rgb = false, uint32_t step = 1);

// The solution's ambient constant and attenuation constants, from its frame of a point-light state: the
// pixels the light does not reach give the ambient, the others the attenuation's 1/(kc + kl d + kq d^2) by
// least squares. A reading is returned only where the frame holds it consistently (docs/lab-shaders.md,
// "Readings found from the frame").
LabFit fitLabReadings(const Scene& scene, const LabGeometry& geometry, const LabFrameState& frame,
                      const Image& solution);

// The lab's formula at one pixel term by term, for a report's worst pixel (docs/lab-shaders.md, "Asking a
// pixel why"): ambient, diffuse and specular, each with object_color and the light's intensity in it, so that
// they add up to the pixel's reference. Under LabMistake::PerVertex, the corners' terms interpolated. The
// N.L, distance, attenuation and spot are the lab's light's; diffuse and specular sum every light.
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
