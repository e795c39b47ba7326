#include "reference/formula.h"

#include "../../shaders/shared_types.h"

#include <algorithm>
#include <cmath>

namespace pl {
namespace {

using glm::dvec3;

// 0^0 = 1 and never pow of a negative base (docs/lighting.md).
double powz(double x, double n) {
    if (n == 0.0) return 1.0;
    if (x <= 0.0) return 0.0;
    return std::pow(x, n);
}

// Everything of one light at the point but the material's colors; the highlight only under lum unless
// `explained` (explain shows N.H where lum cuts it off too).
LightTerm lightAt(const Light& light, const ShadePoint& p, const dvec3& V, Specular specular, bool explained,
                  bool& noHighlight) {
    LightTerm term;
    term.type = light.type;
    dvec3 L;
    if (light.type == LightType::Directional) {
        L = -light.direction;
    } else {
        dvec3 toLight = light.position - p.position;
        double d = glm::length(toLight);
        term.distance = d;
        L = toLight / std::max(d, PL_GUARD_DISTANCE);
        const dvec3& k = light.attenuation;
        term.attenuation = 1.0 / std::max(k.x + k.y * d + k.z * d * d, PL_GUARD_DENOMINATOR);
        if (light.range > 0) term.window = std::clamp(1.0 - std::pow(d / light.range, 4.0), 0.0, 1.0);
        if (light.type == LightType::Spot) {
            term.cosOuter = std::cos(light.outerCone);
            term.cosInner = std::cos(light.innerCone);
            term.coneCos = glm::dot(-L, light.direction);
            double s = (term.coneCos - term.cosOuter) /
                       std::max(term.cosInner - term.cosOuter, PL_GUARD_DENOMINATOR);
            s = std::clamp(s, 0.0, 1.0);
            term.spot = s * s;
        }
    }
    term.toLight = L;
    const dvec3& N = p.normal;
    term.nDotL = glm::dot(N, L);
    term.lum = term.nDotL > PL_GUARD_LUM; // lum: no specular where there is no diffuse, gated above rounding
    if (!term.lum && !explained) return term;
    if (specular == Specular::Blinn) {
        dvec3 H = L + V;
        double h = glm::length(H);
        noHighlight =
            h < PL_GUARD_HALF_VECTOR; // L = -V: no half vector, and no highlight even at shininess 0
        term.highlight = noHighlight ? 0.0 : std::max(glm::dot(N, H / h), 0.0);
    } else {
        dvec3 R = 2.0 * glm::dot(N, L) * N - L; // reflect(-L, N)
        term.highlight = std::max(glm::dot(R, V), 0.0);
    }
    return term;
}

} // namespace

dvec3 shadeReference(const Scene& scene, const Material& m, const ShadePoint& p, Specular specular) {
    ShadeParts parts = shadeReferenceParts(scene, m, p, specular);
    return parts.emission + parts.ambient + parts.lit + parts.specular;
}

ShadeParts shadeReferenceParts(const Scene& scene, const Material& m, const ShadePoint& p, Specular specular,
                               std::vector<LightTerm>* terms) {
    dvec3 kd = m.diffuse * p.vertexColor;
    dvec3 ka = m.ambient * p.vertexColor;
    ShadeParts parts;
    if (m.unlit) {
        parts.lit = kd;
        return parts;
    }
    dvec3 toEye = p.eye - p.position;
    double eyeDistance = glm::length(toEye);
    dvec3 V = eyeDistance > 0 ? toEye / eyeDistance : p.normal;
    parts.emission = m.emissive;
    parts.ambient = scene.ambient * ka;
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& light = scene.lights[i];
        bool noHighlight = false;
        LightTerm term = lightAt(light, p, V, specular, terms != nullptr, noHighlight);
        const double spec = term.lum && !noHighlight ? powz(term.highlight, m.shininess) : 0.0;
        const dvec3 scale = term.attenuation * term.window * term.spot * light.intensity;
        term.diffuse = scale * kd * std::max(term.nDotL, 0.0);
        term.specular = scale * m.specular * spec;
        parts.lit += term.diffuse;
        parts.specular += term.specular;
        if (terms) {
            term.index = uint32_t(i);
            term.attenuation *= term.window;
            terms->push_back(term);
        }
    }
    return parts;
}

} // namespace pl
