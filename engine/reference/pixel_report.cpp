#include "reference/pixel_report.h"
#include "core/image.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace pl {
namespace {

using glm::dvec3;
using nlohmann::json;

json vec(const dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

const char* typeName(LightType t) {
    return t == LightType::Spot ? "spot" : t == LightType::Directional ? "directional" : "point";
}

// The lights' terms of every surface, each times its surface's weight and the exposure, summed per light:
// the pixel's own share of each light. The scalars are the first surface's.
std::vector<LightTerm> pixelLights(const PixelReport& r) {
    std::vector<LightTerm> out;
    std::map<uint32_t, size_t> at;
    for (const SurfaceExplanation& s : r.reference.surfaces)
        for (const LightTerm& t : s.lights) {
            auto [it, fresh] = at.try_emplace(t.index, out.size());
            if (fresh) {
                out.push_back(t);
                out.back().diffuse = out.back().specular = dvec3(0.0);
            }
            out[it->second].diffuse += s.weight * r.exposureScale * t.diffuse;
            out[it->second].specular += s.weight * r.exposureScale * t.specular;
        }
    return out;
}

dvec3 weightedSum(const PixelReport& r, dvec3 SurfaceExplanation::*term) {
    dvec3 sum(0.0);
    for (const SurfaceExplanation& s : r.reference.surfaces)
        sum += s.weight * r.exposureScale * (s.*term);
    return sum;
}

json lightJson(const LightTerm& t, Specular specular) {
    json j = {{"index", t.index},
              {"type", typeName(t.type)},
              {"to_light", vec(t.toLight)},
              {"n_dot_l", t.nDotL},
              {"lum", t.lum ? 1 : 0},
              {specular == Specular::Blinn ? "n_dot_h" : "r_dot_v", t.highlight},
              {"distance", t.distance},
              {"attenuation", t.attenuation},
              {"spot", t.spot},
              {"diffuse", vec(t.diffuse)},
              {"specular", vec(t.specular)}};
    if (specular != Specular::Blinn) j["n_dot_h"] = nullptr;
    if (t.type == LightType::Spot)
        j["cone"] = {{"dot_minus_l_s", t.coneCos},
                     {"cos_cut_off", t.cosOuter},
                     {"cos_inner", t.cosInner},
                     {"inside", t.coneCos > t.cosOuter}};
    return j;
}

json surfaceJson(const SurfaceExplanation& s, const PixelReport& r) {
    json j = {{"triangle", s.triangle},
              {"draw", s.draw},
              {"material", s.material},
              {"material_name", s.materialName},
              {"back_face", s.backFace},
              {"weight", s.weight},
              {"alpha", s.alpha},
              {"position", vec(s.position)},
              {"normal_interpolated", vec(s.interpolatedNormal)},
              {"normal", vec(s.normal)},
              {"view", vec(s.view)},
              {"weights", vec(s.weights)},
              {"emissive", vec(r.exposureScale * s.emissive)},
              {"ambient", vec(r.exposureScale * s.ambient)},
              {"unlit", vec(r.exposureScale * s.unlit)}};
    json lights = json::array();
    for (LightTerm t : s.lights) {
        t.diffuse *= r.exposureScale;
        t.specular *= r.exposureScale;
        lights.push_back(lightJson(t, r.settings.variant.specular));
    }
    j["lights"] = lights;
    return j;
}

bool interpolatesAsSmooth(const FrameSettings& s) {
    return s.variant.interp == Interp::Smooth && s.variant.lighting == Lighting::Fragment;
}

std::string num(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v);
    return text;
}

std::string rgb(const dvec3& v) {
    return "(" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ")";
}

} // namespace

glm::dvec3 asWindowStores(const glm::dvec3& c) {
    return glm::dvec3(quantize(float(c.x), false), quantize(float(c.y), false), quantize(float(c.z), false)) /
           255.0;
}

json explainJson(const PixelReport& r) {
    const PixelExplanation& e = r.reference;
    const dvec3 reference = r.exposureScale * e.color;
    const dvec3 against = r.gpuIsWindow ? asWindowStores(reference) : reference;
    json j = {{"scene", r.scenePath},
              {"pixel", {e.x, e.y}},
              {"size", {r.settings.width, r.settings.height}},
              {"interp", name(r.settings.variant.interp)},
              {"lighting", name(r.settings.variant.lighting)},
              {"specular", name(r.settings.variant.specular)},
              {"hit", !e.surfaces.empty()},
              {"reference", vec(reference)},
              {"gpu", r.gpu ? vec(*r.gpu) : json(nullptr)},
              {"difference", r.gpu ? vec(*r.gpu - against) : json(nullptr)},
              {"exposure_scale", r.exposureScale}};
    if (r.gpuIsWindow) j["gpu_is_window"] = true; // 8-bit, against the reference as the window stores it
    if (e.surfaces.empty()) return j;
    const SurfaceExplanation& front = e.surfaces.front();
    j["object"] = {{"triangle", front.triangle},
                   {"draw", front.draw},
                   {"material", front.material},
                   {"material_name", front.materialName}};
    j["position"] = vec(front.position);
    j["normal_interpolated"] = vec(front.interpolatedNormal);
    j["normal"] = vec(front.normal);
    j["view"] = vec(front.view);
    j["weights"] = vec(front.weights);
    if (!interpolatesAsSmooth(r.settings))
        j["smooth"] = {{"weights", vec(front.smoothWeights)},
                       {"position", vec(front.smoothPosition)},
                       {"normal_interpolated", vec(front.smoothNormal)}};
    j["emissive"] = vec(weightedSum(r, &SurfaceExplanation::emissive));
    j["ambient"] = vec(weightedSum(r, &SurfaceExplanation::ambient));
    j["unlit"] = vec(weightedSum(r, &SurfaceExplanation::unlit));
    j["background"] = vec(r.exposureScale * e.background);
    json lights = json::array();
    for (const LightTerm& t : pixelLights(r))
        lights.push_back(lightJson(t, r.settings.variant.specular));
    j["lights"] = lights;
    if (front.perVertex) {
        json corners = json::array();
        for (const std::vector<LightTerm>& c : front.cornerLights) {
            json cj = json::array();
            for (const LightTerm& t : c)
                cj.push_back(lightJson(t, r.settings.variant.specular));
            corners.push_back(cj);
        }
        j["corners"] = corners;
    }
    if (e.surfaces.size() > 1) {
        json layers = json::array();
        for (const SurfaceExplanation& s : e.surfaces)
            layers.push_back(surfaceJson(s, r));
        j["layers"] = layers;
    }
    return j;
}

std::string explainText(const PixelReport& r) {
    const PixelExplanation& e = r.reference;
    const FrameSettings& fs = r.settings;
    std::string out = r.scenePath + ", pixel " + std::to_string(e.x) + "," + std::to_string(e.y) + " of " +
                      std::to_string(fs.width) + "x" + std::to_string(fs.height) + " (" +
                      name(fs.variant.interp) + ", " + name(fs.variant.lighting) + ", " +
                      name(fs.variant.specular) + ")\n";
    const dvec3 reference = r.exposureScale * e.color;
    if (e.surfaces.empty()) {
        out += "  the ray hits nothing: the background\n";
    } else {
        for (size_t i = 0; i < e.surfaces.size(); ++i) {
            const SurfaceExplanation& s = e.surfaces[i];
            out += "\nsurface " + std::to_string(i + 1) + ": triangle " + std::to_string(s.triangle) +
                   " of draw " + std::to_string(s.draw) + ", material " + std::to_string(s.material) + " '" +
                   s.materialName + "'" + (s.backFace ? ", its back face" : "") +
                   (s.weight != 1.0 ? ", weight " + num(s.weight) + " (alpha " + num(s.alpha) + ")" : "") +
                   "\n";
            out += "  position P  " + rgb(s.position) + "\n";
            out += "  normal      " + rgb(s.interpolatedNormal) + " as interpolated, N = " + rgb(s.normal) +
                   " renormalized\n";
            out += "  view V      " + rgb(s.view) + "\n";
            if (!interpolatesAsSmooth(fs)) {
                out += "  " + std::string(name(fs.variant.interp)) + " weights " + rgb(s.weights) +
                       "; smooth would give weights " + rgb(s.smoothWeights) + ",\n";
                out += "              P " + rgb(s.smoothPosition) + ", normal " + rgb(s.smoothNormal) + "\n";
            }
            const double k = r.exposureScale;
            if (s.unlit != dvec3(0.0)) out += "  unlit: its color Kd = " + rgb(k * s.unlit) + "\n";
            out += "  emissive Ke             = " + rgb(k * s.emissive) + "\n";
            out += "  ambient  Ia Ka          = " + rgb(k * s.ambient) + "\n";
            for (const LightTerm& t : s.lights) {
                out += "  light " + std::to_string(t.index) + " (" + typeName(t.type) +
                       "): N.L = " + num(t.nDotL) +
                       ", lum = " + (t.lum ? "1" : "0 (no specular: the surface faces away)") + ", " +
                       (fs.variant.specular == Specular::Blinn ? "N.H = " : "R.V = ") + num(t.highlight) +
                       "\n";
                if (t.type != LightType::Directional)
                    out += "      distance " + num(t.distance) +
                           ", attenuation 1/(kc + kl d + kq d^2) = " + num(t.attenuation) + "\n";
                if (t.type == LightType::Spot)
                    out += "      cone: dot(-L, S) = " + num(t.coneCos) +
                           (t.coneCos > t.cosOuter ? " > " : " <= ") + "cos(cut_off) = " + num(t.cosOuter) +
                           (t.coneCos > t.cosOuter ? ", inside" : ", outside") + "; falloff clamp((" +
                           num(t.coneCos) + " - " + num(t.cosOuter) + ") / (" + num(t.cosInner) + " - " +
                           num(t.cosOuter) + "), 0, 1)^2 = spot " + num(t.spot) + "\n";
                out += "      diffuse  = " + rgb(k * t.diffuse) + "\n";
                out += "      specular = " + rgb(k * t.specular) + "\n";
            }
            if (s.perVertex)
                out +=
                    "  per-vertex lighting: these terms are the corners' (below in --json), interpolated\n";
        }
        if (e.background != dvec3(0.0))
            out += "\nbackground behind = " + rgb(r.exposureScale * e.background) + "\n";
    }
    out += "\nreference (double, exact)  " + rgb(reference) + "\n";
    if (r.gpu && r.gpuIsWindow) {
        out += "reference in 8 bits         " + rgb(asWindowStores(reference)) + "\n";
        out += "the window shows (8 bits)   " + rgb(*r.gpu) + "\n";
        out += "difference                  " + rgb(*r.gpu - asWindowStores(reference)) + "\n";
    } else if (r.gpu) {
        out += "gpu (" + std::string(name(fs.variant.precision)) + " frame)        " + rgb(*r.gpu) + "\n";
        out += "difference gpu - reference " + rgb(*r.gpu - reference) + "\n";
    }
    return out;
}

} // namespace pl
