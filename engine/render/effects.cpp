#include "render/effects.h"
#include "render/material_textures.h"

#include "../../shaders/shared_types.h"

#include <algorithm>
#include <cmath>

namespace pl {

uint32_t geometryEffects(const Scene& scene) {
    uint32_t switches = 0;
    // An interpolated normal a = sum w_i n_i (w_i >= 0, sum 1) of unit normals whose pairwise dots are at
    // least -1/4 has |a|^2 >= (1 + 2 (-1/4)) / 3 = 1/6: it cannot come near the 1e-6 where the shader falls
    // back to the face normal. Zero or non-unit normals (a scene built in memory may hold them; the loader
    // normalizes), or normals that nearly oppose, need the fallback.
    auto unit = [](const glm::dvec3& n) { return std::abs(glm::length(n) - 1.0) < 1e-3; };
    for (size_t t = 0; t < scene.triangleCount(); ++t) {
        const glm::dvec3 n[3] = {scene.normals[scene.indices[3 * t]], scene.normals[scene.indices[3 * t + 1]],
                                 scene.normals[scene.indices[3 * t + 2]]};
        bool spread =
            glm::dot(n[0], n[1]) < -0.25 || glm::dot(n[1], n[2]) < -0.25 || glm::dot(n[0], n[2]) < -0.25;
        if (!unit(n[0]) || !unit(n[1]) || !unit(n[2]) || spread) {
            switches |= PL_EFFECT_NORMAL_FALLBACK;
            break;
        }
    }
    // From the colors themselves, so that scenes built in memory are judged as loaded ones are.
    for (const glm::dvec3& c : scene.colors)
        if (c != glm::dvec3(1.0)) {
            switches |= PL_EFFECT_VERTEX_COLOR;
            break;
        }
    return switches;
}

Effects effectsOf(const Scene& scene) {
    return effectsOf(scene, drawBounds(scene), geometryEffects(scene));
}

Effects effectsOf(const Scene& scene, const std::vector<Bounds>& bounds, uint32_t forced) {
    Effects e;
    e.lightCount = uint32_t(scene.lights.size());
    for (const Light& l : scene.lights) {
        if (l.type == LightType::Point) e.switches |= PL_EFFECT_POINT;
        if (l.type == LightType::Spot) e.switches |= PL_EFFECT_SPOT;
        if (l.type == LightType::Directional) e.switches |= PL_EFFECT_DIRECTIONAL;
        if (l.type != LightType::Directional && l.range > 0) e.switches |= PL_EFFECT_RANGE;
        // Without this switch f_att is exactly 1, which only [1, 0, 0] gives.
        if (l.type != LightType::Directional && l.attenuation != glm::dvec3(1, 0, 0))
            e.switches |= PL_EFFECT_ATTENUATION;
        // Without this switch kc + kl d + kq d^2 is 0 + 0 + kq d^2: exactly kq d^2, however a*b+c is fused.
        if (l.type != LightType::Directional && (l.attenuation.x != 0 || l.attenuation.y != 0))
            e.switches |= PL_EFFECT_ATTENUATION_KC_KL;
    }
    for (size_t i = 0; i < scene.draws.size(); ++i) {
        const Material& m = scene.materials[scene.draws[i].material];
        if (m.doubleSided) e.switches |= PL_EFFECT_DOUBLE_SIDED;
        if (scene.lights.size() >= kLightListMinimum)
            for (const Light& l : scene.lights)
                if (!lightCanReach(l, bounds.at(i))) e.switches |= PL_EFFECT_LIGHT_LISTS;
        for (const MaterialTexture& t : kMaterialTextures)
            if (m.*t.index >= 0 && (t.unlitToo || !m.unlit)) e.switches |= t.effect;
        if (m.alphaMode == AlphaMode::Mask) e.switches |= PL_EFFECT_ALPHA_MASK;
        if (m.unlit) {
            e.switches |= PL_EFFECT_UNLIT;
            continue;
        }
        if (m.specular != glm::dvec3(0)) e.switches |= PL_EFFECT_SPECULAR;
        if (m.emissive != glm::dvec3(0)) e.switches |= PL_EFFECT_EMISSIVE;
        if (m.ambient != glm::dvec3(0) && scene.ambient != glm::dvec3(0)) e.switches |= PL_EFFECT_AMBIENT;
    }
    e.switches |= forced;
    return e;
}

std::vector<Bounds> drawBounds(const Scene& scene) {
    std::vector<Bounds> out;
    for (const Draw& d : scene.draws) {
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        for (uint32_t c = d.firstIndex; c < d.firstIndex + d.indexCount; ++c) {
            lo = glm::min(lo, scene.positions[scene.indices[c]]);
            hi = glm::max(hi, scene.positions[scene.indices[c]]);
        }
        Bounds b;
        b.lo = lo;
        b.hi = hi;
        const glm::dvec3 center = b.center();
        // The largest squared distance, then its root: the root is correctly rounded and never decreasing,
        // so this is the largest of the distances, to the bit, without a root per corner.
        double squared = 0.0;
        for (uint32_t c = d.firstIndex; c < d.firstIndex + d.indexCount; ++c) {
            const glm::dvec3 v = scene.positions[scene.indices[c]] - center;
            squared = std::max(squared, glm::dot(v, v));
        }
        b.radius = std::sqrt(squared);
        out.push_back(b);
    }
    return out;
}

bool lightCanReach(const Light& l, const Bounds& b) {
    if (l.type == LightType::Directional) return true;
    glm::dvec3 toCenter = b.center() - l.position;
    double dist = glm::length(toCenter);
    if (dist <= b.radius * 1.001 + 1e-6) return true; // the light is inside (or on) the bounds
    // The range window clamp(1 - (d/range)^4, 0, 1) is exactly 0 from d >= range on; keep 0.1% for float d.
    if (l.range > 0 && dist - b.radius >= l.range * 1.001 + 1e-6) return false;
    if (l.type == LightType::Spot) {
        // Outside the cone, the spot factor is exactly 0; the sphere spans an angle asin(r / dist) around its
        // center.
        double theta = std::acos(std::clamp(glm::dot(toCenter / dist, l.direction), -1.0, 1.0));
        double spread = std::asin(std::min(1.0, b.radius / dist));
        if (theta - spread > l.outerCone + 1e-3) return false;
    }
    return true;
}

const std::vector<EffectName>& effectNames() {
    // In the order `info` prints them.
    static const std::vector<EffectName> names = {
        {PL_EFFECT_POINT, "point lights"},
        {PL_EFFECT_SPOT, "spot lights (cones)"},
        {PL_EFFECT_DIRECTIONAL, "directional lights"},
        {PL_EFFECT_RANGE, "finite range"},
        {PL_EFFECT_ATTENUATION, "distance attenuation other than [1,0,0]"},
        {PL_EFFECT_ATTENUATION_KC_KL, "constant or linear attenuation (kc or kl not 0)"},
        {PL_EFFECT_SPECULAR, "specular"},
        {PL_EFFECT_EMISSIVE, "emissive"},
        {PL_EFFECT_AMBIENT, "ambient"},
        {PL_EFFECT_VERTEX_COLOR, "vertex colors"},
        {PL_EFFECT_DOUBLE_SIDED, "double-sided faces"},
        {PL_EFFECT_UNLIT, "unlit materials"},
        {PL_EFFECT_LIGHT_LISTS, "light lists (a light out of some draw's reach)"},
        {PL_EFFECT_TEXTURES, "textures (base color, emissive)"},
        {PL_EFFECT_ALPHA_MASK, "alpha mask"},
    };
    static const std::vector<EffectName> all = [] {
        std::vector<EffectName> out = names;
        for (const MaterialTexture& t : kMaterialTextures) // the maps with a switch of their own
            if (t.effectName) out.push_back({t.effect, t.effectName});
        out.push_back({PL_EFFECT_NORMAL_FALLBACK, "normals that can vanish (face normal fallback)"});
        return out;
    }();
    return all;
}

std::string describe(const Effects& e) {
    std::string s = "  lights: " + std::to_string(e.lightCount) + "\n";
    for (const EffectName& n : effectNames())
        s += std::string("  ") + n.name + ": " + ((e.switches & n.bit) ? "yes" : "no") + "\n";
    return s;
}

} // namespace pl
