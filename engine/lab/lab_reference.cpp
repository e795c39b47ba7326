#include "lab/lab_reference.h"

#include "../../shaders/shared_types.h"
#include "core/constants.h"
#include "reference/reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <thread>

namespace pl {
namespace {

using glm::dvec3;

// The most lights a lab frame shades: the lab's and the extra ones a solution declares.
constexpr size_t kMaxLabLights = 8;

double powz(double x, double n) {
    if (n == 0) return 1.0;
    return x <= 0 ? 0.0 : std::pow(x, n);
}

// One light's part of the lab's formula at a point, in the parts the interpretations combine differently:
// computed once per point, and each interpretation's color from them.
struct LabLightTerms {
    double distance = 0, diffuse = 0, blinn = 0, phong = 0, spot = 1;
    double lambert = 0, blinnPower = 0, phongPower = 0; // the same before kd and ks, for the bonus's colors
    bool inCone = true, isSpot = false;
};
struct LabTerms {
    std::array<LabLightTerms, kMaxLabLights> light;
    size_t count = 0;
};

LabLightTerms labLightTerms(const Light& light, const dvec3& P, const dvec3& N, const LabFrameState& f,
                            const LabMaterial& m, LabMistake mistake) {
    const double shininess = f.shininess.value_or(m.shininess);
    const double kd = m.kd * f.kdScale, ks = m.ks * f.ksScale;
    LabLightTerms t;
    dvec3 toLight = light.position - P;
    t.distance = glm::length(toLight);
    dvec3 L = toLight / std::max(t.distance, PL_GUARD_DISTANCE);
    if (mistake == LabMistake::LightToSurface) L = -L;
    dvec3 toEye = f.eye - P;
    dvec3 V = toEye / std::max(glm::length(toEye), 1e-12);
    const double nDotL = glm::dot(N, L);
    t.lambert = std::max(nDotL, 0.0);
    t.diffuse = kd * t.lambert;
    // The skeleton's gate is `diffuse_light > 0`: with kd = 0 (an isolating state) it gates on N.L alone.
    if (nDotL > PL_GUARD_LUM || mistake == LabMistake::NoLumGate) {
        dvec3 H = L + V;
        double h = glm::length(H);
        t.blinnPower = h < PL_GUARD_HALF_VECTOR ? 0.0 : powz(std::max(glm::dot(N, H / h), 0.0), shininess);
        t.blinn = h < PL_GUARD_HALF_VECTOR ? 0.0 : ks * t.blinnPower;
        dvec3 R = 2.0 * glm::dot(N, L) * N - L; // reflect(-L, N)
        if (mistake == LabMistake::ReflectSignWrong) R = -R;
        t.phongPower = powz(std::max(glm::dot(R, V), 0.0), shininess);
        t.phong = ks * t.phongPower;
    }
    if (mistake == LabMistake::SpecularMissing) t.blinn = t.phong = t.blinnPower = t.phongPower = 0;
    if (light.type == LightType::Spot) {
        t.isSpot = true;
        const double s = glm::dot(-L, light.direction);
        const double cutoff = mistake == LabMistake::DegreesToCos   ? light.outerCone / kRadiansPerDegree
                              : mistake == LabMistake::RadiansTwice ? light.outerCone * kRadiansPerDegree
                                                                    : light.outerCone;
        const double c = std::cos(cutoff);
        const double x = (s - c) / std::max(1.0 - c, PL_GUARD_DENOMINATOR);
        t.inCone = mistake == LabMistake::ConeInverted ? s < c : s > c;
        t.spot = !t.inCone                              ? 0.0
                 : mistake == LabMistake::LinearFalloff ? x
                 : mistake == LabMistake::FalloffCubed  ? x * x * x
                                                        : x * x;
    }
    return t;
}

LabTerms labTerms(const dvec3& P, const dvec3& N, const LabFrameState& f, const LabMaterial& m,
                  LabMistake mistake) {
    LabTerms t;
    t.count = std::min(labLightCount(f), kMaxLabLights);
    for (size_t i = 0; i < t.count; ++i)
        t.light[i] = labLightTerms(labLight(f, i), P, N, f, m, mistake);
    return t;
}

double labAttenuation(const LabInterpretation& in, const Light& light, double d) {
    if (light.type == LightType::Spot && !in.spotAttenuation) return 1.0;
    const dvec3& k = in.attenuation == LabAttenuation::Custom ? in.custom : light.attenuation;
    switch (in.attenuation) {
    case LabAttenuation::None:
        return 1.0;
    case LabAttenuation::InverseSquare:
        return 1.0 / std::max(d * d, PL_GUARD_DENOMINATOR);
    case LabAttenuation::ClampedSquare:
        return 1.0 / std::max(d * d, 1.0);
    case LabAttenuation::Scene:
    case LabAttenuation::Custom:
        return 1.0 / std::max(k.x + k.y * d + k.z * d * d, PL_GUARD_DENOMINATOR);
    }
    return 1.0;
}

// A light's color times its intensity as the reading takes it: the lab's white light leaves a dark one dark.
dvec3 labIntensity(const LabInterpretation& in, const Light& light) {
    return in.whiteLight && light.intensity != dvec3(0.0) ? dvec3(1.0) : light.intensity;
}

// One light's diffuse and specular as the mistake combines them with its attenuation and spot factor:
// {diffuse, specular}, before the light's color.
std::pair<double, double> litParts(const LabLightTerms& t, double attenuation, double diffuse,
                                   double specular, LabMistake mistake) {
    if (mistake == LabMistake::AttenuationAdded) return {t.spot * (attenuation + diffuse), t.spot * specular};
    if (mistake == LabMistake::SpotFactorAdded)
        return {t.inCone ? attenuation * diffuse + (t.isSpot ? t.spot : 0.0) : 0.0,
                t.inCone ? attenuation * specular : 0.0};
    return {attenuation * t.spot * diffuse, attenuation * t.spot * specular};
}

bool isBonusMistake(LabMistake m) {
    return m == LabMistake::EmissiveLeftOut || m == LabMistake::AmbientFromSource ||
           m == LabMistake::KaReplacedByKd || m == LabMistake::ObjectColorKept;
}

// Whether the ambient term is dropped here: outside the lab's spot's cone, under NoAmbientOutside.
bool ambientDropped(const LabTerms& t, LabMistake mistake) {
    return mistake == LabMistake::NoAmbientOutside && t.light[0].isSpot && !t.light[0].inCone;
}

// The lab's light's distance, attenuation and spot factor at the point, as a pixel's terms report them.
LabPixelTerms labLightFactors(const LabTerms& t, const LabFrameState& f, const LabInterpretation& in) {
    LabPixelTerms out;
    out.distance = t.light[0].distance;
    out.spot = t.light[0].spot;
    out.attenuation = labAttenuation(in, f.light, out.distance);
    return out;
}

// The lab's formula in its terms: ambient, diffuse and specular, each with object_color in it.
LabPixelTerms labColorTerms(const LabTerms& t, const LabFrameState& f, const LabMaterial& m,
                            const LabInterpretation& in, LabMistake mistake) {
    LabPixelTerms out = labLightFactors(t, f, in);
    const dvec3 tint = mistake == LabMistake::LightUntinted ? dvec3(1.0) : m.objectColor;
    for (size_t i = 0; i < t.count; ++i) {
        const Light& light = labLight(f, i);
        const LabLightTerms& l = t.light[i];
        const double specular = in.specular == Specular::Blinn ? l.blinn : l.phong;
        const auto [d, s] = litParts(l, labAttenuation(in, light, l.distance), l.diffuse, specular, mistake);
        const dvec3 color = labIntensity(in, light) * tint;
        out.diffuse += color * d;
        out.specular += color * s;
    }
    out.ambient = m.objectColor * f.ambient * in.ambientScale *
                  (in.ambient == LabAmbient::KdObjectColor ? m.kd * f.kdScale : 1.0);
    if (ambientDropped(t, mistake)) out.ambient = dvec3(0.0);
    if (mistake == LabMistake::LightingDiscarded) {
        out.diffuse = out.specular = dvec3(0.0);
        out.ambient = m.objectColor;
    }
    return out;
}

// labColorTerms' total, without the terms: what every pixel of every reading computes.
dvec3 labColor(const LabTerms& t, const LabFrameState& f, const LabMaterial& m, const LabInterpretation& in,
               LabMistake mistake) {
    if (mistake == LabMistake::LightingDiscarded) return m.objectColor;
    dvec3 lit(0.0);
    for (size_t i = 0; i < t.count; ++i) {
        const Light& light = labLight(f, i);
        const LabLightTerms& l = t.light[i];
        const double specular = in.specular == Specular::Blinn ? l.blinn : l.phong;
        const auto [d, s] = litParts(l, labAttenuation(in, light, l.distance), l.diffuse, specular, mistake);
        lit += labIntensity(in, light) * (d + s);
    }
    const double ambient =
        ambientDropped(t, mistake)
            ? 0.0
            : in.ambientScale * (in.ambient == LabAmbient::KdObjectColor ? m.kd * f.kdScale : 1.0);
    const dvec3 tint = mistake == LabMistake::LightUntinted ? dvec3(1.0) : m.objectColor;
    return m.objectColor * f.ambient * ambient + tint * lit;
}

// The bonus's full RGB model at a point, in its terms (docs/lab-shaders.md, "The bonus").
LabPixelTerms labRgbTerms(const LabTerms& t, const LabFrameState& f, const LabMaterial& m,
                          const LabInterpretation& in, LabMistake mistake) {
    LabPixelTerms out = labLightFactors(t, f, in);
    for (size_t i = 0; i < t.count; ++i) {
        const Light& light = labLight(f, i);
        const LabLightTerms& l = t.light[i];
        const dvec3 I = labIntensity(in, light);
        const double power = in.specular == Specular::Blinn ? l.blinnPower : l.phongPower;
        const auto [d, s] = litParts(l, labAttenuation(in, light, l.distance), l.lambert, power, mistake);
        out.diffuse += I * m.kdColor * f.kdScale * d;
        out.specular += I * m.ksColor * f.ksScale * s;
    }
    const dvec3 I = labIntensity(in, f.light);
    out.emissive = mistake == LabMistake::EmissiveLeftOut ? dvec3(0.0) : m.ke;
    out.ambient = mistake == LabMistake::AmbientFromSource ? m.ka * I
                  : mistake == LabMistake::KaReplacedByKd  ? m.kdColor * f.ambient
                                                           : m.ka * f.ambient;
    if (ambientDropped(t, mistake)) out.ambient = dvec3(0.0);
    if (mistake == LabMistake::ObjectColorKept) {
        out.emissive *= m.objectColor;
        out.ambient *= m.objectColor;
        out.diffuse *= m.objectColor;
        out.specular *= m.objectColor;
    }
    return out;
}

// A vertex normal as the lab's vertices carry it: the face's where it vanishes.
dvec3 labCornerNormal(const Scene& scene, size_t corner) {
    const dvec3& n = scene.normals[scene.indices[corner]];
    return glm::length(n) < 1e-6 ? scene.faceNormals[corner / 3] : n;
}

// Where a pixel's ray meets its triangle, as the lab's fragment shader sees it: the corners' weights, the
// interpolated position, and the normal normalized per fragment (unless the mistake leaves it as
// interpolated, or lets Model's translation into it).
struct LabSurface {
    uint32_t triangle;
    dvec3 weights, position, normal;
};
LabSurface labSurface(const Scene& scene, const LabGeometry& g, size_t pixel, LabMistake mistake) {
    LabSurface s;
    s.triangle = g.ids[pixel] - 1;
    s.weights = dvec3(1.0 - g.hits[pixel].x - g.hits[pixel].y, g.hits[pixel].x, g.hits[pixel].y);
    dvec3 P(0.0), n(0.0);
    for (int k = 0; k < 3; ++k) {
        const size_t c = 3 * size_t(s.triangle) + size_t(k);
        P += s.weights[k] * scene.positions[scene.indices[c]];
        n += s.weights[k] * labCornerNormal(scene, c);
    }
    if (mistake == LabMistake::NormalTranslated) n += g.centers[g.drawOf[s.triangle]];
    const double len = glm::length(n);
    s.position = P;
    s.normal = mistake == LabMistake::UnnormalizedNormal ? n
               : len > 1e-12                             ? n / len
                                                         : scene.faceNormals[s.triangle];
    return s;
}

// The lab's terms at one corner of the triangle, for per-vertex lighting.
LabTerms labCornerTerms(const Scene& scene, uint32_t triangle, int k, const LabFrameState& frame,
                        const LabMaterial& m) {
    const size_t c = 3 * size_t(triangle) + size_t(k);
    return labTerms(scene.positions[scene.indices[c]], labCornerNormal(scene, c), frame, m, LabMistake::None);
}

// Shades every pixel the geometry hits in each interpretation, calling visit(pixel, interpretation, color)
// from several threads, each with its own `slot` (0 to threads - 1) so that the caller can keep per-thread
// sums.
template <class Visit>
void shadeLab(const Scene& scene, const LabGeometry& g, const LabFrameState& frame,
              const std::vector<LabInterpretation>& interpretations, LabMistake mistake, bool rgb,
              unsigned threads, Visit visit, uint32_t step = 1) {
    auto colorOf = [&](const LabTerms& t, const LabMaterial& m, const LabInterpretation& in, LabMistake mk) {
        return rgb ? labRgbTerms(t, frame, m, in, mk).total() : labColor(t, frame, m, in, mk);
    };
    // The lab's own mistakes are of the shading; the bonus's of the colors, with the terms as they should be.
    const LabMistake termsMistake = isBonusMistake(mistake) ? LabMistake::None : mistake;
    std::vector<LabMaterial> materials;
    for (const Material& m : scene.materials)
        materials.push_back(labMaterial(m));
    auto shadeRows = [&](unsigned slot) {
        for (uint32_t y = slot * step; y < g.height; y += threads * step)
            for (size_t pixel = size_t(y) * g.width; pixel < size_t(y + 1) * g.width; pixel += step) {
                if (g.ids[pixel] == kBackgroundId) continue;
                const LabSurface surface = labSurface(scene, g, pixel, mistake);
                const uint32_t t = surface.triangle;
                const LabMaterial& m = materials[scene.draws[g.drawOf[t]].material];
                const dvec3& w = surface.weights;
                if (mistake == LabMistake::PerVertex) {
                    // Each interpretation's color at the three vertices, interpolated.
                    LabTerms corner[3];
                    for (int k = 0; k < 3; ++k)
                        corner[k] = labCornerTerms(scene, t, k, frame, m);
                    for (size_t i = 0; i < interpretations.size(); ++i) {
                        dvec3 color(0.0);
                        for (int k = 0; k < 3; ++k)
                            color += w[k] * colorOf(corner[k], m, interpretations[i], LabMistake::None);
                        visit(slot, pixel, i, color);
                    }
                    continue;
                }
                const LabTerms terms = labTerms(surface.position, surface.normal, frame, m, termsMistake);
                for (size_t i = 0; i < interpretations.size(); ++i)
                    visit(slot, pixel, i, colorOf(terms, m, interpretations[i], mistake));
            }
    };
    std::vector<std::thread> pool;
    for (unsigned i = 1; i < threads; ++i)
        pool.emplace_back(shadeRows, i);
    shadeRows(0);
    for (std::thread& th : pool)
        th.join();
}

unsigned labThreads() {
    return std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
}

} // namespace

std::string labNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return text;
}

std::vector<LabInterpretation> labInterpretations(const Light& light, const LabFit& fit) {
    std::vector<LabInterpretation> out;
    // The lab's own readings first, then those with the constants found from the frame: where both pass, the
    // verdict names the lab's.
    for (bool fitted : {false, true}) {
        std::vector<std::pair<LabAmbient, double>> ambients = {{LabAmbient::ObjectColor, 1.0},
                                                               {LabAmbient::KdObjectColor, 1.0}};
        if (fitted && fit.ambientScale) ambients.push_back({fit.ambient, *fit.ambientScale});
        for (bool white : {false, true}) {
            if (white && light.intensity == glm::dvec3(1.0)) break;
            for (Specular s : {Specular::Blinn, Specular::Phong}) {
                std::vector<std::pair<LabAttenuation, glm::dvec3>> forms = {
                    {LabAttenuation::Scene, {}},
                    {LabAttenuation::InverseSquare, {}},
                    {LabAttenuation::None, {}},
                    {LabAttenuation::ClampedSquare, {}}};
                const std::optional<glm::dvec3>& custom =
                    s == Specular::Blinn ? fit.blinnAttenuation : fit.phongAttenuation;
                if (fitted && custom) forms.push_back({LabAttenuation::Custom, *custom});
                for (const auto& [a, k] : forms)
                    for (bool spotAttenuation : {true, false})
                        for (const auto& [am, scale] : ambients) {
                            // The fitted pass adds only what the lab's pass has not.
                            if (fitted && a != LabAttenuation::Custom && scale == 1.0) continue;
                            LabInterpretation in;
                            in.ambient = am;
                            in.ambientScale = scale;
                            in.attenuation = a;
                            in.custom = k;
                            in.spotAttenuation = spotAttenuation;
                            in.specular = s;
                            in.whiteLight = white;
                            out.push_back(in);
                        }
            }
        }
    }
    return out;
}

std::string describe(const LabInterpretation& in, bool rgb) {
    std::string s = rgb ? "the bonus's full RGB model, " : "";
    s += in.specular == Specular::Blinn ? "Blinn" : "Phong";
    const glm::dvec3& k = in.custom;
    s += in.attenuation == LabAttenuation::Scene           ? ", attenuation 1/(kc + kl d + kq d^2)"
         : in.attenuation == LabAttenuation::InverseSquare ? ", attenuation 1/d^2"
         : in.attenuation == LabAttenuation::ClampedSquare ? ", attenuation 1/max(d^2, 1)"
         : in.attenuation == LabAttenuation::Custom
             ? ", attenuation 1/(" + labNumber(k.x) + " + " + labNumber(k.y) + " d + " + labNumber(k.z) +
                   " d^2) (yours)"
             : ", no attenuation";
    if (in.attenuation != LabAttenuation::None && !in.spotAttenuation) s += " (none in spot mode)";
    if (!rgb) {
        const std::string a = labNumber(0.25 * in.ambientScale);
        s += in.ambient == LabAmbient::ObjectColor ? ", ambient " + a + " object_color"
                                                   : ", ambient " + a + " kd object_color";
    }
    if (in.whiteLight) s += ", the lab's white light (not the scene's light color)";
    return s;
}

const std::vector<LabMistakeInfo>& labMistakes() {
    static const std::vector<LabMistakeInfo> all = {
        {LabMistake::NoLumGate, "no lum gate",
         "specular is added where the light is behind the surface (no lum gate on N.L)"},
        {LabMistake::LinearFalloff, "linear falloff", "the spot's falloff is linear, not quadratic"},
        {LabMistake::DegreesToCos, "degrees to cos", "cos() is given the cut-off in degrees"},
        {LabMistake::ConeInverted, "cone inverted", "the cone test is inverted: lit outside the cone"},
        {LabMistake::UnnormalizedNormal, "N not normalized", "N is not normalized per fragment"},
        {LabMistake::PerVertex, "per vertex", "the lighting is computed per vertex, not per fragment"},
        {LabMistake::LightToSurface, "L from the light", "L points from the light to the surface"},
        {LabMistake::AttenuationAdded, "attenuation added", "the attenuation is added instead of multiplied"},
        {LabMistake::LightingDiscarded, "lighting discarded",
         "the lighting is computed but not used: the output is object_color alone"},
        {LabMistake::SpecularMissing, "specular missing", "the specular term never reaches the color"},
        {LabMistake::NormalTranslated, "normal translated",
         "the normal is transformed with w = 1: Model's translation leaks into it"},
        {LabMistake::ReflectSignWrong, "reflect sign", "R = reflect(L, N): the sign of L is wrong"},
        {LabMistake::NoAmbientOutside, "no ambient outside the cone",
         "outside the spot's cone the color is black: the ambient term is only added inside it"},
        {LabMistake::LightUntinted, "light not tinted",
         "diffuse and specular are not multiplied by object_color"},
        {LabMistake::FalloffCubed, "falloff exponent", "the spot's falloff exponent is 3, not 2"},
        {LabMistake::RadiansTwice, "radians twice", "the cut-off is converted to radians twice"},
        {LabMistake::SpotFactorAdded, "spot factor added",
         "the spot's factor is added to the light instead of multiplying it"},
        {LabMistake::HardcodedLight, "light hard-coded",
         "the light's position is hard-coded: the frame does not follow light_position", false, false},
        {LabMistake::HardcodedDirection, "spot direction hard-coded",
         "the spot's direction is hard-coded: the frame does not follow light_direction", false, false},
        {LabMistake::HardcodedCutoff, "cut-off hard-coded",
         "the cut-off is hard-coded: the frame does not follow the cut-off keys", false, false},
        {LabMistake::HardcodedShininess, "shininess hard-coded",
         "the shininess is hard-coded: the frame does not follow material_shininess", false, false},
        {LabMistake::Quantized, "light quantized",
         "the light is quantized into a few levels (toon shading), not the lab's smooth formula", false,
         false},
        {LabMistake::ExtraLight, "extra light", "a light the lab does not have lights the scene", false,
         false},
        {LabMistake::OutputNotWritten, "output not written",
         "the vertex shader never writes an output the fragment shader reads", false, false},
        {LabMistake::EmissiveLeftOut, "emissive left out", "the emissive term K_e is left out", true},
        {LabMistake::AmbientFromSource, "ambient from the source",
         "the ambient term is lit by the source (K_a I) instead of the ambient light (K_a I_a)", true},
        {LabMistake::KaReplacedByKd, "K_a replaced by K_d", "the ambient term uses K_d instead of K_a", true},
        {LabMistake::ObjectColorKept, "object_color kept", "object_color is still multiplied in", true},
    };
    return all;
}

LabDifference labDifference(const Image& frame, const Image& reference) {
    LabDifference d;
    const size_t pixels = size_t(frame.width) * frame.height;
    if (frame.width != reference.width || frame.height != reference.height || !pixels)
        return {1.0, INFINITY, INFINITY};
    size_t off = 0;
    double sum = 0;
    for (size_t p = 0; p < pixels; ++p) {
        bool pixelOff = false;
        for (int k = 0; k < 3; ++k) {
            const double a = frame.rgb[3 * p + size_t(k)], b = reference.rgb[3 * p + size_t(k)];
            const double e = std::isfinite(a) ? std::abs(a - b) : INFINITY;
            d.maxError = std::max(d.maxError, e);
            sum += std::isfinite(e) ? e : 1.0;
            pixelOff = pixelOff || labChannelOff(a, b);
        }
        off += pixelOff;
    }
    d.shareOff = double(off) / double(pixels);
    d.meanError = sum / double(3 * pixels);
    return d;
}

namespace {

std::vector<uint32_t> drawOfTriangles(const Scene& scene) {
    std::vector<uint32_t> drawOf(scene.triangleCount(), 0);
    for (uint32_t d = 0; d < scene.draws.size(); ++d)
        for (uint32_t c = scene.draws[d].firstIndex;
             c < scene.draws[d].firstIndex + scene.draws[d].indexCount; c += 3)
            drawOf[c / 3] = d;
    return drawOf;
}

std::vector<glm::dvec3> drawCenters(const Scene& scene) {
    std::vector<glm::dvec3> out;
    for (const Draw& d : scene.draws)
        out.push_back(labDrawCenter(scene, d));
    return out;
}

} // namespace

glm::dvec3 labDrawCenter(const Scene& scene, const Draw& d) {
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (uint32_t c = d.firstIndex; c < d.firstIndex + d.indexCount; ++c) {
        lo = glm::min(lo, scene.positions[scene.indices[c]]);
        hi = glm::max(hi, scene.positions[scene.indices[c]]);
    }
    return d.indexCount ? 0.5 * (lo + hi) : glm::dvec3(0.0);
}

LabGeometry labGeometry(const Scene& scene, uint32_t width, uint32_t height) {
    FrameSettings settings;
    settings.width = width;
    settings.height = height;
    ReferenceOptions options;
    options.hits = true;
    // Visibility only: the lighting it computes is phonglab's and is dropped.
    ReferenceFrame frame = renderReference(scene, settings, options);
    LabGeometry g;
    g.width = width;
    g.height = height;
    g.ids = std::move(frame.ids);
    g.hits = std::move(frame.hits);
    g.drawOf = drawOfTriangles(scene);
    g.centers = drawCenters(scene);
    return g;
}

LabGeometry labGeometryOfPixel(const Scene& scene, const PixelExplanation& pixel) {
    LabGeometry g;
    g.width = g.height = 1;
    g.ids = {pixel.id};
    // The opaque hit's barycentrics of vertices 1 and 2, as ReferenceFrame::hits holds them.
    const glm::dvec3 w = pixel.surfaces.empty() ? glm::dvec3(1, 0, 0) : pixel.surfaces.back().smoothWeights;
    g.hits = {glm::dvec2(w.y, w.z)};
    g.drawOf = drawOfTriangles(scene);
    g.centers = drawCenters(scene);
    return g;
}

Image renderLabReference(const Scene& scene, const LabGeometry& g, const LabFrameState& frame,
                         const LabInterpretation& interpretation, LabMistake mistake, bool rgb) {
    Image out(g.width, g.height);
    shadeLab(scene, g, frame, {interpretation}, mistake, rgb, labThreads(),
             [&](unsigned, size_t pixel, size_t, const dvec3& color) {
                 for (int c = 0; c < 3; ++c)
                     out.rgb[pixel * 3 + size_t(c)] = float(color[c]);
             });
    return out;
}

std::vector<LabDifference> labReferenceDifferences(const Scene& scene, const LabGeometry& g,
                                                   const LabFrameState& frame,
                                                   const std::vector<LabInterpretation>& interpretations,
                                                   const Image& solution, LabMistake mistake, bool rgb,
                                                   uint32_t step) {
    step = std::max(step, 1u);
    // Readings this frame cannot tell apart are shaded once: with no spot, whether spot mode keeps the
    // attenuation; with only spots that drop it, the point light's form.
    bool anySpot = false, allSpots = true;
    for (size_t i = 0; i < labLightCount(frame); ++i) {
        const bool spot = labLight(frame, i).type == LightType::Spot;
        anySpot = anySpot || spot;
        allSpots = allSpots && spot;
    }
    std::vector<LabInterpretation> distinct;
    std::vector<size_t> slotOf;
    for (LabInterpretation in : interpretations) {
        if (!anySpot) in.spotAttenuation = true;
        if (allSpots && !in.spotAttenuation)
            in.attenuation = LabAttenuation::None, in.custom = glm::dvec3(0.0);
        size_t at = std::find(distinct.begin(), distinct.end(), in) - distinct.begin();
        if (at == distinct.size()) distinct.push_back(in);
        slotOf.push_back(at);
    }
    if (distinct.size() < interpretations.size()) {
        const std::vector<LabDifference> once =
            labReferenceDifferences(scene, g, frame, distinct, solution, mistake, rgb, step);
        std::vector<LabDifference> out;
        for (size_t slot : slotOf)
            out.push_back(once[slot]);
        return out;
    }
    // The pixels looked at: every step-th of every step-th row.
    const size_t pixels = size_t((g.width + step - 1) / step) * ((g.height + step - 1) / step);
    std::vector<LabDifference> out(interpretations.size(), {1.0, INFINITY, INFINITY});
    if (solution.width != g.width || solution.height != g.height || !pixels) return out;
    const unsigned threads = labThreads();
    struct Sums {
        std::vector<size_t> off;
        std::vector<double> max, sum;
    };
    std::vector<Sums> sums(threads, {std::vector<size_t>(interpretations.size(), 0),
                                     std::vector<double>(interpretations.size(), 0.0),
                                     std::vector<double>(interpretations.size(), 0.0)});
    auto add = [&](unsigned slot, size_t pixel, size_t i, const dvec3& color) {
        bool off = false;
        for (int k = 0; k < 3; ++k) {
            // The reference as the float image would hold it, so that both paths agree to the bit.
            const double a = solution.rgb[3 * pixel + size_t(k)], b = double(float(color[k]));
            const double e = std::isfinite(a) ? std::abs(a - b) : INFINITY;
            sums[slot].max[i] = std::max(sums[slot].max[i], e);
            sums[slot].sum[i] += std::isfinite(e) ? e : 1.0;
            off = off || labChannelOff(a, b);
        }
        sums[slot].off[i] += off;
    };
    shadeLab(scene, g, frame, interpretations, mistake, rgb, threads, add, step);
    // The background: the reference is black there.
    size_t backgroundOff = 0;
    double backgroundMax = 0, backgroundSum = 0;
    for (size_t p = 0; p < size_t(g.width) * g.height; ++p) {
        if (g.ids[p] != kBackgroundId || (p % g.width) % step || (p / g.width) % step) continue;
        bool off = false;
        for (int k = 0; k < 3; ++k) {
            const double a = solution.rgb[3 * p + size_t(k)];
            const double e = std::isfinite(a) ? std::abs(a) : INFINITY;
            backgroundMax = std::max(backgroundMax, e);
            backgroundSum += std::isfinite(e) ? e : 1.0;
            off = off || labChannelOff(a, 0.0);
        }
        backgroundOff += off;
    }
    for (size_t i = 0; i < interpretations.size(); ++i) {
        size_t off = backgroundOff;
        double max = backgroundMax, sum = backgroundSum;
        for (const Sums& s : sums) {
            off += s.off[i];
            max = std::max(max, s.max[i]);
            sum += s.sum[i];
        }
        out[i] = {double(off) / double(pixels), max, sum / double(3 * pixels)};
    }
    return out;
}

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// Whether nearly all of `v` lies within `relative` of its median.
bool consistent(const std::vector<double>& v, double m, double relative) {
    size_t near = 0;
    for (double x : v)
        near += std::abs(x - m) <= relative * std::abs(m) + 1e-4;
    return v.size() >= 50 && double(near) >= 0.9 * double(v.size());
}

// Least squares of y = kc + kl d + kq d^2 with non-negative constants over the subsets of terms; the one
// with the smallest residual. Empty when no subset fits.
std::optional<glm::dvec3> fitInverse(const std::vector<std::array<double, 3>>& samples) {
    std::optional<glm::dvec3> best;
    double bestResidual = INFINITY;
    for (int mask = 1; mask < 8; ++mask) {
        int terms[3], n = 0;
        for (int k = 0; k < 3; ++k)
            if (mask & (1 << k)) terms[n++] = k;
        // Normal equations over the chosen powers of d (0, 1, 2), weighted by each sample's signal.
        double A[3][4] = {};
        for (const auto& s : samples) {
            const double d = s[0], y = s[1], w = s[2];
            const double p[3] = {1.0, d, d * d};
            for (int r = 0; r < n; ++r) {
                for (int c = 0; c < n; ++c)
                    A[r][c] += w * p[terms[r]] * p[terms[c]];
                A[r][3] += w * p[terms[r]] * y;
            }
        }
        // Gaussian elimination with partial pivoting.
        bool singular = false;
        for (int c = 0; c < n && !singular; ++c) {
            int pivot = c;
            for (int r = c + 1; r < n; ++r)
                if (std::abs(A[r][c]) > std::abs(A[pivot][c])) pivot = r;
            if (std::abs(A[pivot][c]) < 1e-12) singular = true;
            for (int k = 0; k < 4; ++k)
                std::swap(A[c][k], A[pivot][k]);
            for (int r = 0; r < n && !singular; ++r) {
                if (r == c) continue;
                const double f = A[r][c] / A[c][c];
                for (int k = c; k < 4; ++k)
                    A[r][k] -= f * A[c][k];
            }
        }
        if (singular) continue;
        glm::dvec3 k(0.0);
        bool negative = false;
        for (int r = 0; r < n; ++r) {
            k[terms[r]] = A[r][3] / A[r][r];
            negative = negative || k[terms[r]] < 0;
        }
        if (negative) continue;
        double residual = 0, weight = 0;
        for (const auto& s : samples) {
            const double predicted = k.x + k.y * s[0] + k.z * s[0] * s[0];
            residual += s[2] * (predicted - s[1]) * (predicted - s[1]);
            weight += s[2];
        }
        residual /= std::max(weight, 1e-12);
        if (residual < bestResidual) bestResidual = residual, best = k;
    }
    return best;
}

} // namespace

LabFit fitLabReadings(const Scene& scene, const LabGeometry& g, const LabFrameState& frame,
                      const Image& solution) {
    LabFit fit;
    if (frame.light.type != LightType::Point || !frame.extraLights.empty()) return fit;
    std::vector<LabMaterial> materials;
    for (const Material& m : scene.materials)
        materials.push_back(labMaterial(m));
    struct Sample {
        size_t pixel;
        LabLightTerms terms;
        const LabMaterial* material;
    };
    std::vector<Sample> samples;
    for (size_t pixel = 0; pixel < size_t(g.width) * g.height; ++pixel) {
        if (g.ids[pixel] == kBackgroundId) continue;
        const LabSurface s = labSurface(scene, g, pixel, LabMistake::None);
        const LabMaterial& m = materials[scene.draws[g.drawOf[s.triangle]].material];
        samples.push_back(
            {pixel, labLightTerms(frame.light, s.position, s.normal, frame, m, LabMistake::None), &m});
    }
    // The ambient constant: where the light adds nothing, the frame is the ambient term alone.
    std::vector<double> plain, withKd;
    for (const Sample& s : samples) {
        if (s.terms.lambert > 0) continue;
        for (int c = 0; c < 3; ++c) {
            const double base = s.material->objectColor[c] * frame.ambient[c];
            const double value = solution.rgb[3 * s.pixel + size_t(c)];
            if (base < 0.02 || !std::isfinite(value)) continue;
            plain.push_back(value / base);
            withKd.push_back(value / (base * s.material->kd));
        }
    }
    std::optional<double> scale;
    for (auto [reading, ratios] :
         {std::pair{LabAmbient::ObjectColor, &plain}, {LabAmbient::KdObjectColor, &withKd}}) {
        const double m = median(*ratios);
        // An ambient of the student's own, between 0.02 and 0.5 where the lab has 0.25: none is no ambient,
        // and one that makes the object's full color is no lighting.
        if (!std::isfinite(m) || !consistent(*ratios, m, 0.01) || m < 0.08 || m > 2.0) continue;
        if (std::abs(m - 1.0) > 0.005) {
            fit.ambient = reading;
            fit.ambientScale = m;
        }
        scale = m;
        break;
    }
    // The attenuation: where the light does reach, what is left after the ambient over the light's diffuse
    // and specular gives 1 / attenuation at each distance.
    const double ambientScale = scale.value_or(1.0);
    for (Specular model : {Specular::Blinn, Specular::Phong}) {
        std::vector<std::array<double, 3>> points;
        for (const Sample& s : samples) {
            const LabMaterial& m = *s.material;
            const double lit = s.terms.diffuse + (model == Specular::Blinn ? s.terms.blinn : s.terms.phong);
            if (lit < 0.05) continue;
            int c = 0;
            for (int k = 1; k < 3; ++k)
                if (m.objectColor[k] * frame.light.intensity[k] > m.objectColor[c] * frame.light.intensity[c])
                    c = k;
            const double tint = m.objectColor[c] * frame.light.intensity[c];
            if (tint < 0.05) continue;
            const double ambient =
                m.objectColor[c] * frame.ambient[c] * ambientScale *
                (fit.ambient == LabAmbient::KdObjectColor && fit.ambientScale ? m.kd : 1.0);
            const double value = solution.rgb[3 * s.pixel + size_t(c)];
            const double attenuation = (value - ambient) / (tint * lit);
            if (!std::isfinite(attenuation) || attenuation <= 1e-4) continue;
            points.push_back({s.terms.distance, 1.0 / attenuation, lit});
        }
        if (points.size() < 100) continue;
        std::optional<glm::dvec3> k = fitInverse(points);
        if (!k) continue;
        // Held only where it predicts the frame's attenuation within 1% nearly everywhere.
        size_t near = 0;
        for (const auto& p : points) {
            const double predicted = k->x + k->y * p[0] + k->z * p[0] * p[0];
            near += std::abs(predicted - p[1]) <= 0.01 * std::abs(p[1]);
        }
        if (double(near) < 0.95 * double(points.size())) continue;
        // Rounded to three figures, as a student writes constants.
        for (int i = 0; i < 3; ++i)
            (*k)[i] = std::stod(labNumber((*k)[i]));
        (model == Specular::Blinn ? fit.blinnAttenuation : fit.phongAttenuation) = k;
    }
    return fit;
}

LabPixelTerms labPixelTerms(const Scene& scene, const LabGeometry& g, const LabFrameState& frame,
                            const LabInterpretation& in, uint32_t x, uint32_t y, LabMistake mistake,
                            bool rgb) {
    auto termsOf = [&](const LabTerms& t, const LabMaterial& m, LabMistake mk) {
        return rgb ? labRgbTerms(t, frame, m, in, mk) : labColorTerms(t, frame, m, in, mk);
    };
    const LabMistake termsMistake = isBonusMistake(mistake) ? LabMistake::None : mistake;
    LabPixelTerms out;
    const size_t pixel = size_t(y) * g.width + x;
    if (x >= g.width || y >= g.height || g.ids[pixel] == kBackgroundId) return out;
    const LabSurface surface = labSurface(scene, g, pixel, mistake);
    const uint32_t t = surface.triangle;
    const LabMaterial m = labMaterial(scene.materials[scene.draws[g.drawOf[t]].material]);
    const dvec3 &w = surface.weights, &P = surface.position, &N = surface.normal;
    if (mistake == LabMistake::PerVertex) {
        for (int k = 0; k < 3; ++k) {
            const LabPixelTerms corner = termsOf(labCornerTerms(scene, t, k, frame, m), m, LabMistake::None);
            out.emissive += w[k] * corner.emissive;
            out.ambient += w[k] * corner.ambient;
            out.diffuse += w[k] * corner.diffuse;
            out.specular += w[k] * corner.specular;
        }
    } else {
        const LabPixelTerms terms = termsOf(labTerms(P, N, frame, m, termsMistake), m, mistake);
        out.emissive = terms.emissive;
        out.ambient = terms.ambient;
        out.diffuse = terms.diffuse;
        out.specular = terms.specular;
        out.attenuation = terms.attenuation;
        out.spot = terms.spot;
    }
    out.hit = true;
    out.position = P;
    out.normal = N;
    const dvec3 toLight = frame.light.position - P;
    out.distance = glm::length(toLight);
    out.nDotL = glm::dot(N, toLight / std::max(out.distance, PL_GUARD_DISTANCE));
    out.lum = out.nDotL > PL_GUARD_LUM;
    return out;
}

} // namespace pl
