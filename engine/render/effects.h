#pragma once
// The effect set of a scene: which parts of the lighting formula it can exercise. Specialized pipelines
// compile out the rest; the uber pipeline reads the same switches from the uniform buffer at run time.
#include "scene/scene.h"

#include <compare>
#include <cstdint>
#include <string>
#include <vector>

namespace pl {

// Bits of Effects::switches, shared with GLSL as PL_EFFECT_* in shaders/shared_types.h.
struct Effects {
    uint32_t switches = 0; // PL_EFFECT_* that the shader must evaluate
    uint32_t lightCount = 0;
};

// A draw's box around its vertices, and the sphere about the box's center that holds them.
struct Bounds {
    glm::dvec3 lo{0.0}, hi{0.0};
    double radius = 0.0;
    glm::dvec3 center() const { return (lo + hi) * 0.5; }
};

// Light lists are worth reading from this many lights on. With fewer, evaluating a light that adds exactly
// zero costs less than the indexed reads a list takes (docs/specialization.md has the measurements).
constexpr size_t kLightListMinimum = 9;

Effects effectsOf(const Scene& scene);
// The bits that come from the meshes alone (vertex normals and colors): a walk over every vertex.
uint32_t geometryEffects(const Scene& scene);
// The same as effectsOf(scene), with the draws' bounds and the geometry bits already at hand (the renderer
// keeps both: the viewer moves lights every frame, never vertices); `forced` may add bits of its own.
Effects effectsOf(const Scene& scene, const std::vector<Bounds>& bounds, uint32_t forced);

std::vector<Bounds> drawBounds(const Scene& scene);
// Per-draw light lists: a light is left out for a draw only where its contribution is exactly zero everywhere
// on the draw's bounding sphere (beyond a finite range, or outside a spot's cone), with a margin for float
// rounding.
bool lightCanReach(const Light& light, const Bounds& bounds);
// Every PL_EFFECT_* switch by name, once: `info`'s lines, and the test that every bit of PL_EFFECT_ALL has
// one.
struct EffectName {
    uint32_t bit;
    const char* name;
};
const std::vector<EffectName>& effectNames();
std::string describe(const Effects& effects); // one line per effect, for `phonglab info SCENE`

} // namespace pl
