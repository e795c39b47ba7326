#include "lab/lab_reference.h"

#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <thread>

namespace pl {
namespace {

using glm::dvec3;

double powz(double x, double n) {
    if (n == 0) return 1.0;
    return x <= 0 ? 0.0 : std::pow(x, n);
}

// The lab's formula at one point (docs/lab-shaders.md) in the parts the interpretations combine
// differently: the point's terms are computed once, and each interpretation's color from them.
struct LabTerms {
    double distance = 0, diffuse = 0, blinn = 0, phong = 0, spot = 1;
    double lambert = 0, blinnPower = 0, phongPower = 0; // the same before kd and ks, for the bonus's colors
};

LabTerms labTerms(const dvec3& P, const dvec3& N, const LabFrameState& f, const LabMaterial& m,
                  LabMistake mistake) {
    const Light& light = f.light;
    const double shininess = f.shininess.value_or(m.shininess);
    LabTerms t;
    dvec3 toLight = light.position - P;
    t.distance = glm::length(toLight);
    dvec3 L = toLight / std::max(t.distance, 1e-6);
    if (mistake == LabMistake::LightToSurface) L = -L;
    dvec3 toEye = f.eye - P;
    dvec3 V = toEye / std::max(glm::length(toEye), 1e-12);
    const double nDotL = glm::dot(N, L);
    t.lambert = std::max(nDotL, 0.0);
    t.diffuse = m.kd * t.lambert;
    if (nDotL > 1e-5 || mistake == LabMistake::NoLumGate) {
        dvec3 H = L + V;
        double h = glm::length(H);
        t.blinnPower = h < 1e-6 ? 0.0 : powz(std::max(glm::dot(N, H / h), 0.0), shininess);
        t.blinn = h < 1e-6 ? 0.0 : m.ks * t.blinnPower;
        dvec3 R = 2.0 * glm::dot(N, L) * N - L; // reflect(-L, N)
        t.phongPower = powz(std::max(glm::dot(R, V), 0.0), shininess);
        t.phong = m.ks * t.phongPower;
    }
    if (light.type == LightType::Spot) {
        const double s = glm::dot(-L, light.direction);
        const double cutoff = mistake == LabMistake::DegreesToCos ? light.outerCone * 180.0 / std::numbers::pi
                                                                  : light.outerCone;
        const double c = std::cos(cutoff);
        const double x = (s - c) / std::max(1.0 - c, 1e-4);
        const bool inside = mistake == LabMistake::ConeInverted ? s < c : s > c;
        t.spot = !inside ? 0.0 : mistake == LabMistake::LinearFalloff ? x : x * x;
    }
    return t;
}

double labAttenuation(const LabInterpretation& in, const Light& light, double d) {
    const dvec3& k = light.attenuation;
    if (in.attenuation == LabAttenuation::InverseSquare) return 1.0 / std::max(d * d, 1e-4);
    if (in.attenuation == LabAttenuation::Scene) return 1.0 / std::max(k.x + k.y * d + k.z * d * d, 1e-4);
    return 1.0;
}

dvec3 labColor(const LabTerms& t, const LabFrameState& f, const LabMaterial& m, const LabInterpretation& in,
               LabMistake mistake) {
    const Light& light = f.light;
    const double attenuation = labAttenuation(in, light, t.distance);
    const double specular = in.specular == Specular::Blinn ? t.blinn : t.phong;
    const double lit = mistake == LabMistake::AttenuationAdded
                           ? t.spot * (attenuation + t.diffuse + specular)
                           : attenuation * t.spot * (t.diffuse + specular);
    const dvec3 ambient = f.ambient * (in.ambient == LabAmbient::KdObjectColor ? m.kd : 1.0);
    return m.objectColor * (ambient + (in.whiteLight ? dvec3(1.0) : light.intensity) * lit);
}

bool isBonusMistake(LabMistake m) {
    return m == LabMistake::EmissiveLeftOut || m == LabMistake::AmbientFromSource ||
           m == LabMistake::KaReplacedByKd || m == LabMistake::ObjectColorKept;
}

// The bonus's full RGB model at a point, in its terms (docs/lab-shaders.md, "The bonus").
LabPixelTerms labRgbTerms(const LabTerms& t, const LabFrameState& f, const LabMaterial& m,
                          const LabInterpretation& in, LabMistake mistake) {
    LabPixelTerms out;
    out.attenuation = labAttenuation(in, f.light, t.distance);
    out.spot = t.spot;
    out.distance = t.distance;
    const dvec3 I = in.whiteLight ? dvec3(1.0) : f.light.intensity;
    const double power = in.specular == Specular::Blinn ? t.blinnPower : t.phongPower;
    const double scale = mistake == LabMistake::AttenuationAdded ? t.spot : out.attenuation * t.spot;
    out.diffuse = I * m.kdColor *
                  (mistake == LabMistake::AttenuationAdded ? t.spot * (out.attenuation + t.lambert)
                                                           : scale * t.lambert);
    out.specular = I * m.ksColor * (scale * power);
    out.emissive = mistake == LabMistake::EmissiveLeftOut ? dvec3(0.0) : m.ke;
    out.ambient = mistake == LabMistake::AmbientFromSource ? m.ka * I
                  : mistake == LabMistake::KaReplacedByKd  ? m.kdColor * f.ambient
                                                           : m.ka * f.ambient;
    if (mistake == LabMistake::ObjectColorKept) {
        out.emissive *= m.objectColor;
        out.ambient *= m.objectColor;
        out.diffuse *= m.objectColor;
        out.specular *= m.objectColor;
    }
    return out;
}

// labColor in its three terms (their sum equals it up to rounding).
LabPixelTerms labColorTerms(const LabTerms& t, const LabFrameState& f, const LabMaterial& m,
                            const LabInterpretation& in, LabMistake mistake) {
    LabPixelTerms out;
    out.attenuation = labAttenuation(in, f.light, t.distance);
    out.spot = t.spot;
    out.distance = t.distance;
    const double specular = in.specular == Specular::Blinn ? t.blinn : t.phong;
    const dvec3 light = (in.whiteLight ? dvec3(1.0) : f.light.intensity) * m.objectColor;
    const double diffuse =
        mistake == LabMistake::AttenuationAdded ? out.attenuation + t.diffuse : out.attenuation * t.diffuse;
    out.diffuse = light * (t.spot * diffuse);
    out.specular =
        light * (t.spot * (mistake == LabMistake::AttenuationAdded ? specular : out.attenuation * specular));
    out.ambient = m.objectColor * f.ambient * (in.ambient == LabAmbient::KdObjectColor ? m.kd : 1.0);
    return out;
}

// A vertex normal as the lab's vertices carry it: the face's where it vanishes.
dvec3 labCornerNormal(const Scene& scene, size_t corner) {
    const dvec3& n = scene.normals[scene.indices[corner]];
    return glm::length(n) < 1e-6 ? scene.faceNormals[corner / 3] : n;
}

// Where a pixel's ray meets its triangle, as the lab's fragment shader sees it: the corners' weights, the
// interpolated position, and the normal normalized per fragment (unless the mistake leaves it as
// interpolated).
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

} // namespace

std::vector<LabInterpretation> labInterpretations(const Light& light) {
    std::vector<LabInterpretation> out;
    for (bool white : {false, true}) {
        if (white && light.intensity == glm::dvec3(1.0)) break;
        for (Specular s : {Specular::Blinn, Specular::Phong})
            for (LabAttenuation a :
                 {LabAttenuation::Scene, LabAttenuation::InverseSquare, LabAttenuation::None})
                for (LabAmbient am : {LabAmbient::ObjectColor, LabAmbient::KdObjectColor})
                    out.push_back({am, a, s, white});
    }
    return out;
}

std::string describe(const LabInterpretation& in, bool rgb) {
    std::string s = rgb ? "the bonus's full RGB model, " : "";
    s += in.specular == Specular::Blinn ? "Blinn" : "Phong";
    s += in.attenuation == LabAttenuation::Scene           ? ", attenuation 1/(kc + kl d + kq d^2)"
         : in.attenuation == LabAttenuation::InverseSquare ? ", attenuation 1/d^2"
                                                           : ", no attenuation";
    if (!rgb)
        s += in.ambient == LabAmbient::ObjectColor ? ", ambient 0.25 object_color"
                                                   : ", ambient 0.25 kd object_color";
    if (in.whiteLight) s += ", the lab's white light (not the scene's light color)";
    return s;
}

const std::vector<LabMistakeInfo>& labMistakes() {
    static const std::vector<LabMistakeInfo> all = {
        {LabMistake::NoLumGate, "no lum gate",
         "specular is added where the light is behind the surface (no lum gate)"},
        {LabMistake::LinearFalloff, "linear falloff", "the spot's falloff is linear, not quadratic"},
        {LabMistake::DegreesToCos, "degrees to cos", "cos() is given the cut-off in degrees"},
        {LabMistake::ConeInverted, "cone inverted", "the cone test is inverted: lit outside the cone"},
        {LabMistake::UnnormalizedNormal, "N not normalized", "N is not normalized per fragment"},
        {LabMistake::PerVertex, "per vertex", "the lighting is computed per vertex, not per fragment"},
        {LabMistake::LightToSurface, "L from the light", "L points from the light to the surface"},
        {LabMistake::AttenuationAdded, "attenuation added", "the attenuation is added instead of multiplied"},
        {LabMistake::EmissiveLeftOut, "emissive left out", "the emissive term K_e is left out", true},
        {LabMistake::AmbientFromSource, "ambient from the source",
         "the ambient term is lit by the source (K_a I) instead of the ambient light (K_a I_a)", true},
        {LabMistake::KaReplacedByKd, "K_a replaced by K_d", "the ambient term uses K_d instead of K_a", true},
        {LabMistake::ObjectColorKept, "object_color kept", "object_color is still multiplied in", true},
    };
    return all;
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

} // namespace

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
    return g;
}

std::vector<Image> renderLabReferences(const Scene& scene, const LabGeometry& g, const LabFrameState& frame,
                                       const std::vector<LabInterpretation>& interpretations,
                                       LabMistake mistake, bool rgb) {
    auto colorOf = [&](const LabTerms& t, const LabMaterial& m, const LabInterpretation& in, LabMistake mk) {
        return rgb ? labRgbTerms(t, frame, m, in, mk).total() : labColor(t, frame, m, in, mk);
    };
    // The lab's own mistakes are of the shading; the bonus's of the colors, with the terms as they should be.
    const LabMistake termsMistake = isBonusMistake(mistake) ? LabMistake::None : mistake;
    std::vector<Image> out(interpretations.size(), Image(g.width, g.height));
    std::vector<LabMaterial> materials;
    for (const Material& m : scene.materials)
        materials.push_back(labMaterial(m));
    auto shadeRows = [&](uint32_t firstRow, uint32_t rowStep) {
        for (uint32_t y = firstRow; y < g.height; y += rowStep)
            for (size_t pixel = size_t(y) * g.width; pixel < size_t(y + 1) * g.width; ++pixel) {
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
                        for (int c = 0; c < 3; ++c)
                            out[i].rgb[pixel * 3 + size_t(c)] = float(color[c]);
                    }
                    continue;
                }
                const LabTerms terms = labTerms(surface.position, surface.normal, frame, m, termsMistake);
                for (size_t i = 0; i < interpretations.size(); ++i) {
                    const dvec3 color = colorOf(terms, m, interpretations[i], mistake);
                    for (int c = 0; c < 3; ++c)
                        out[i].rgb[pixel * 3 + size_t(c)] = float(color[c]);
                }
            }
    };
    const unsigned threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (unsigned i = 1; i < threads; ++i)
        pool.emplace_back(shadeRows, i, threads);
    shadeRows(0, threads);
    for (std::thread& th : pool)
        th.join();
    return out;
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
    out.nDotL = glm::dot(N, toLight / std::max(out.distance, 1e-6));
    out.lum = out.nDotL > 1e-5;
    return out;
}

} // namespace pl
