#pragma once
// The formula of docs/lighting.md at one point, in double, written out apart from the GLSL on purpose, so
// that a slip in one cannot hide in the other. The reference renderer shades with it; `explain` shows its
// terms one by one.
#include "core/shading.h"
#include "scene/scene.h"

#include <glm/glm.hpp>

#include <vector>

namespace pl {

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

// One light's share of a point's color, with every factor on the way (docs/lighting.md, "Explaining a
// pixel"). diffuse and specular are already multiplied by the light's intensity, attenuation and spot factor.
struct LightTerm {
    uint32_t index = 0;
    LightType type = LightType::Point;
    glm::dvec3 toLight{0.0}; // L, unit
    double distance = 0.0;   // to a point or spot light; 0 for a directional one
    double nDotL = 0.0;
    bool lum = false;         // N.L above the gate: only then is there a specular term
    double highlight = 0.0;   // N.H (Blinn) or R.V (Phong), clamped at 0, before the exponent
    double attenuation = 1.0; // 1 / (kc + kl d + kq d^2), times the range window where the light has a range
    double window = 1.0;      // KHR_lights_punctual's range window alone (1 without a range)
    double spot = 1.0;        // the cone factor: 1 for point and directional lights, 0 outside a spot's cone
    double coneCos = 0.0;     // dot(-L, S), the spot's test value
    double cosOuter = 0.0, cosInner = 0.0;
    glm::dvec3 diffuse{0.0}, specular{0.0};
};

// With `terms`, each light's LightTerm is appended to it.
ShadeParts shadeReferenceParts(const Scene& scene, const Material& material, const ShadePoint& point,
                               Specular specular, std::vector<LightTerm>* terms = nullptr);
// Their sum: the color of an untextured point.
glm::dvec3 shadeReference(const Scene& scene, const Material& material, const ShadePoint& point,
                          Specular specular);

} // namespace pl
