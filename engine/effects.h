#pragma once
// The effect set of a scene: which parts of the lighting formula it can exercise. Specialized pipelines
// compile out the rest; the uber pipeline reads the same switches from the uniform buffer at run time.
#include "scene.h"

#include <compare>
#include <cstdint>
#include <string>
#include <vector>

namespace pl {

// Bits of Effects::switches, shared with GLSL as PL_EFFECT_* in shaders/shared_types.h.
struct Effects {
    uint32_t switches = 0; // PL_EFFECT_* that the shader must evaluate
    uint32_t lightCount = 0;
    // Reported, not specialized (they are per draw): vertex colors, double-sided faces, unlit materials.
    bool vertexColors = false, doubleSided = false, unlit = false;
};

Effects effectsOf(const Scene& scene);

// Per-draw light lists: a light is left out for a draw only where its contribution is exactly zero everywhere
// on the draw's bounding sphere (beyond a finite range, or outside a spot's cone), with a margin for float
// rounding.
struct Bounds {
    glm::dvec3 center{0.0};
    double radius = 0.0;
};
std::vector<Bounds> drawBounds(const Scene& scene);
bool lightCanReach(const Light& light, const Bounds& bounds);
std::string describe(const Effects& effects); // one line per effect, for `phonglab info SCENE`

} // namespace pl
