#include "lab/lab_uniforms.h"

#include "core/constants.h"
#include "core/untrusted_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace pl {
namespace {

// A quantity's value: 1 scalar, 3 (a vector) or 16 (a column-major matrix) numbers; w is what a vec4 gets
// as its fourth: 1 for points and colors, 0 for directions.
struct Value {
    int count = 1;
    double v[16] = {};
    double w = 1.0;
};

Value scalar(double x) {
    Value out;
    out.v[0] = x;
    return out;
}
Value vector(const glm::dvec3& x, double w = 1.0) {
    Value out;
    out.count = 3;
    for (int i = 0; i < 3; ++i)
        out.v[i] = x[i];
    out.w = w;
    return out;
}
Value matrix(const glm::dmat4& m) {
    Value out;
    out.count = 16;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            out.v[4 * c + r] = m[c][r];
    return out;
}

Value valueOf(const LabBinding& b, const LabFrameState& f, const LabDrawState& d, size_t element = 0) {
    const Light& l = labLight(f, size_t(b.light) + element);
    switch (b.quantity) {
    case LabQuantity::Model:
        return matrix(d.model);
    case LabQuantity::View:
        return matrix(f.view);
    case LabQuantity::Projection:
        return matrix(f.projection);
    case LabQuantity::LightPosition:
        return vector(l.position);
    case LabQuantity::LightDirection:
        return vector(l.direction, 0.0);
    case LabQuantity::EyePosition:
        return vector(f.eye);
    case LabQuantity::MaterialKd:
        return scalar(d.material.kd * f.kdScale);
    case LabQuantity::MaterialKs:
        return scalar(d.material.ks * f.ksScale);
    case LabQuantity::MaterialShininess:
        return scalar(f.shininess.value_or(d.material.shininess));
    case LabQuantity::ObjectColor:
        return vector(d.material.objectColor);
    case LabQuantity::Spot:
        return scalar(l.type == LightType::Spot ? b.on : b.off);
    case LabQuantity::CutoffDeg:
        return scalar(l.outerCone / kRadiansPerDegree);
    case LabQuantity::CutoffRad:
        return scalar(l.outerCone);
    case LabQuantity::CosCutoff:
        return scalar(std::cos(l.outerCone));
    case LabQuantity::Attenuation:
        return vector(l.attenuation, 0.0);
    case LabQuantity::LightColor:
        return vector(l.intensity);
    case LabQuantity::Ambient:
    case LabQuantity::AmbientIntensity:
        return vector(f.ambient);
    case LabQuantity::Ke:
        return vector(d.material.ke);
    case LabQuantity::Ka:
        return vector(d.material.ka);
    case LabQuantity::Kd:
        return vector(d.material.kdColor * f.kdScale);
    case LabQuantity::Ks:
        return vector(d.material.ksColor * f.ksScale);
    case LabQuantity::LightIntensity:
        return vector(l.intensity);
    }
    return {};
}

int countOf(LabQuantity q) {
    return valueOf(LabBinding(q), LabFrameState{}, LabDrawState{}).count;
}

enum class Scalar { Float, Int, Uint, Bool };
struct GlType {
    Scalar scalar = Scalar::Float;
    int components = 1; // 1 to 4, or 9 / 16 for mat3 / mat4
};
std::optional<GlType> glType(int t) {
    switch (t) {
    case 0x1406:
        return GlType{Scalar::Float, 1};
    case 0x8B50:
        return GlType{Scalar::Float, 2};
    case 0x8B51:
        return GlType{Scalar::Float, 3};
    case 0x8B52:
        return GlType{Scalar::Float, 4};
    case 0x1404:
        return GlType{Scalar::Int, 1};
    case 0x8B53:
        return GlType{Scalar::Int, 2};
    case 0x8B54:
        return GlType{Scalar::Int, 3};
    case 0x8B55:
        return GlType{Scalar::Int, 4};
    case 0x1405:
        return GlType{Scalar::Uint, 1};
    case 0x8B56:
        return GlType{Scalar::Bool, 1};
    case 0x8B5B:
        return GlType{Scalar::Float, 9};
    case 0x8B5C:
        return GlType{Scalar::Float, 16};
    default:
        return std::nullopt;
    }
}

// Whether a uniform of this type can hold a value of `count` numbers: a scalar fills any scalar or vector
// (broadcast), a vector a vec3 or vec4, a matrix a mat4 or mat3 (its upper 3x3).
bool holds(const GlType& t, int count) {
    if (count == 1) return t.components <= 4;
    if (count == 3) return t.scalar == Scalar::Float && (t.components == 3 || t.components == 4);
    return t.components == 9 || t.components == 16;
}

const char* kindOf(int count) {
    return count == 1 ? "a number" : count == 3 ? "a vec3" : "a mat4";
}

void store(unsigned char* at, Scalar s, double x) {
    switch (s) {
    case Scalar::Float: {
        float f = float(x);
        std::memcpy(at, &f, 4);
        break;
    }
    case Scalar::Int: {
        int32_t i = int32_t(std::lround(std::clamp(x, -2147483648.0, 2147483647.0)));
        std::memcpy(at, &i, 4);
        break;
    }
    case Scalar::Uint:
    case Scalar::Bool: {
        uint32_t u =
            s == Scalar::Bool ? uint32_t(x != 0.0) : uint32_t(std::lround(std::clamp(x, 0.0, 4294967295.0)));
        std::memcpy(at, &u, 4);
        break;
    }
    }
}

} // namespace

const std::vector<LabQuantityInfo>& labQuantities() {
    static const std::vector<LabQuantityInfo> list = {
        {LabQuantity::Model, "model", "mat4: the draw's object to world"},
        {LabQuantity::View, "view", "mat4: world to camera"},
        {LabQuantity::Projection, "projection", "mat4: camera to Vulkan clip space"},
        {LabQuantity::LightPosition, "light_position", "vec3: the light's position"},
        {LabQuantity::LightDirection, "light_direction", "vec3: the spot's direction, unit"},
        {LabQuantity::EyePosition, "eye_position", "vec3: the camera's position"},
        {LabQuantity::MaterialKd, "material_kd", "number: the draw's diffuse coefficient"},
        {LabQuantity::MaterialKs, "material_ks", "number: the draw's specular coefficient"},
        {LabQuantity::MaterialShininess, "material_shininess", "number: the draw's shininess"},
        {LabQuantity::ObjectColor, "object_color", "vec3: the draw's color"},
        {LabQuantity::Spot, "spot", "number: 1 while the light is a spot (F), else 0"},
        {LabQuantity::CutoffDeg, "cutoff_deg", "number: the spot's cut-off in degrees (= and -)"},
        {LabQuantity::CutoffRad, "cutoff_rad", "number: the cut-off in radians"},
        {LabQuantity::CosCutoff, "cos_cutoff", "number: the cosine of the cut-off"},
        {LabQuantity::Attenuation, "attenuation", "vec3: (kc, kl, kq) of 1 / (kc + kl d + kq d^2)"},
        {LabQuantity::LightColor, "light_color", "vec3: the light's color times its intensity"},
        {LabQuantity::Ambient, "ambient", "vec3: the scene's ambient intensity (0.25 in the lab)"},
        {LabQuantity::Ke, "ke", "vec3: the draw's emissive color K_e (the bonus)"},
        {LabQuantity::Ka, "ka", "vec3: the draw's ambient color K_a (the bonus)"},
        {LabQuantity::Kd, "kd", "vec3: the draw's diffuse color K_d (the bonus)"},
        {LabQuantity::Ks, "ks", "vec3: the draw's specular color K_s (the bonus)"},
        {LabQuantity::LightIntensity, "light_intensity",
         "vec3: the light's color times its intensity (the bonus)"},
        {LabQuantity::AmbientIntensity, "ambient_intensity",
         "vec3: the ambient light's intensity I_a (the bonus)"},
    };
    return list;
}

std::optional<LabQuantity> parseLabQuantity(const std::string& name) {
    for (const LabQuantityInfo& q : labQuantities())
        if (name == q.name) return q.quantity;
    return std::nullopt;
}

LabBindings frameworkBindings() {
    LabBindings b = {{"Model", LabQuantity::Model},
                     {"View", LabQuantity::View},
                     {"Projection", LabQuantity::Projection},
                     {"material_ke", LabQuantity::Ke},
                     {"material_ka", LabQuantity::Ka}};
    for (LabQuantity q : {LabQuantity::LightPosition, LabQuantity::LightDirection, LabQuantity::EyePosition,
                          LabQuantity::MaterialKd, LabQuantity::MaterialKs, LabQuantity::MaterialShininess,
                          LabQuantity::ObjectColor})
        for (const LabQuantityInfo& info : labQuantities())
            if (info.quantity == q) b[info.name] = q;
    return b;
}

bool addLabBinding(LabBindings& bindings, const std::string& mapping, std::string& problem) {
    size_t eq = mapping.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == mapping.size()) {
        problem = "a mapping is NAME=QUANTITY, not '" +
                  (mapping.size() > 60 ? mapping.substr(0, 60) + "..." : mapping) + "'";
        return false;
    }
    std::string name = mapping.substr(0, eq), quantity = mapping.substr(eq + 1);
    std::optional<LabQuantity> q = parseLabQuantity(quantity);
    if (!q) {
        // The student's text, quoted at most 60 bytes long (docs/security.md).
        auto cut = [](const std::string& s) { return s.size() > 60 ? s.substr(0, 60) + "..." : s; };
        problem = cut(mapping) + ": unknown quantity '" + cut(quantity) + "' (one of";
        for (const LabQuantityInfo& info : labQuantities())
            problem += std::string(" ") + info.name;
        problem += ")";
        return false;
    }
    bindings[name] = *q;
    return true;
}

std::string addFolderLabBindings(LabBindings& bindings, const std::string& dir) {
    const std::string path = (std::filesystem::path(dir) / kLabUniformsFile).string();
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return "";
    std::string text, errors;
    try {
        std::vector<unsigned char> bytes = readFileInFolder(dir, kLabUniformsFile, uint64_t(1) << 16);
        text.assign(bytes.begin(), bytes.end());
    } catch (const std::exception& e) {
        return std::string(e.what()) + "\n";
    }
    std::istringstream in(text);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        line.erase(std::find(line.begin(), line.end(), '#'), line.end());
        line.erase(0, line.find_first_not_of(" \t\r"));
        line.erase(line.find_last_not_of(" \t\r") + 1);
        std::string problem;
        if (!line.empty() && !addLabBinding(bindings, line, problem))
            errors += path + ":" + std::to_string(number) + ": " + problem + "\n";
    }
    return errors;
}

LabMaterial labMaterial(const Material& m) {
    LabMaterial out;
    out.kd = std::max({m.diffuse.x, m.diffuse.y, m.diffuse.z});
    out.objectColor = out.kd > 0 ? m.diffuse / out.kd : glm::dvec3(0.0);
    out.ks = std::max({m.specular.x, m.specular.y, m.specular.z});
    out.shininess = m.shininess;
    out.ke = m.emissive;
    out.ka = m.ambient;
    out.kdColor = m.diffuse;
    out.ksColor = m.specular;
    return out;
}

std::optional<LabBinding> labBindingOf(const LabUniform& u, const LabBindings& bindings) {
    auto b = bindings.find(u.name);
    std::optional<LabBinding> out = b != bindings.end() ? std::optional(b->second) : std::nullopt;
    if (!out)
        if (std::optional<LabQuantity> q = parseLabQuantity(u.name)) out = LabBinding(*q);
    if (!out) return out;
    std::optional<GlType> t = glType(u.glType);
    const bool vector = t && t->scalar == Scalar::Float && (t->components == 3 || t->components == 4);
    if (out->quantity == LabQuantity::MaterialKd && vector) out->quantity = LabQuantity::Kd;
    if (out->quantity == LabQuantity::MaterialKs && vector) out->quantity = LabQuantity::Ks;
    return out;
}

const Light& labLight(const LabFrameState& frame, size_t index) {
    if (index == 0) return frame.light;
    if (index - 1 < frame.extraLights.size()) return frame.extraLights[index - 1];
    // A light the solution declares and the state has none for: black, and far enough that any distance
    // attenuation leaves nothing of it either (docs/lab-shaders.md, "More than one light").
    static const Light dark = [] {
        Light l;
        l.type = LightType::Point;
        l.position = glm::dvec3(0.0, 1e4, 0.0);
        l.direction = glm::dvec3(0.0, -1.0, 0.0);
        l.intensity = glm::dvec3(0.0);
        return l;
    }();
    return dark;
}

bool isPerLightQuantity(LabQuantity q) {
    switch (q) {
    case LabQuantity::LightPosition:
    case LabQuantity::LightDirection:
    case LabQuantity::Spot:
    case LabQuantity::CutoffDeg:
    case LabQuantity::CutoffRad:
    case LabQuantity::CosCutoff:
    case LabQuantity::Attenuation:
    case LabQuantity::LightColor:
    case LabQuantity::LightIntensity:
        return true;
    default:
        return false;
    }
}

bool declaresLabBonus(const LabProgram& program, const LabBindings& bindings) {
    for (const LabUniform& u : program.uniforms) {
        std::optional<LabBinding> b = labBindingOf(u, bindings);
        if (!b) continue;
        const LabQuantity q = b->quantity;
        if (q == LabQuantity::Ke || q == LabQuantity::Ka || q == LabQuantity::Kd || q == LabQuantity::Ks)
            return true;
    }
    return false;
}

std::vector<std::string> unfilledLabUniforms(const LabProgram& program, const LabBindings& bindings) {
    std::vector<std::string> out;
    for (const LabUniform& u : program.uniforms) {
        std::optional<LabBinding> b = labBindingOf(u, bindings);
        std::optional<GlType> t = glType(u.glType);
        if (!b) {
            out.push_back(u.name + " (no quantity: map it with --uniform " + u.name + "=QUANTITY)");
        } else if (!t || !holds(*t, countOf(b->quantity))) {
            out.push_back(u.name + " (" + glTypeName(u.glType) + " cannot hold " +
                          kindOf(countOf(b->quantity)) + ")");
        } else if (u.arraySize != 1 && !isPerLightQuantity(b->quantity)) {
            out.push_back(u.name + " (an array of a quantity that is not one per light)");
        }
    }
    return out;
}

void writeLabUniforms(const LabProgram& program, const LabBindings& bindings, const LabFrameState& frame,
                      const LabDrawState& draw, std::span<unsigned char> block) {
    std::fill(block.begin(), block.end(), 0);
    for (const LabUniform& u : program.uniforms) {
        std::optional<LabBinding> b = labBindingOf(u, bindings);
        std::optional<GlType> t = glType(u.glType);
        if (!b || !t || (u.arraySize != 1 && !isPerLightQuantity(b->quantity))) continue;
        // std140, as the relaxed rules lay out the default block: a matrix is columns 16 bytes apart.
        const size_t bytes = t->components == 9 ? 44 : t->components == 16 ? 64 : 4 * size_t(t->components);
        for (uint32_t element = 0; element < u.arraySize; ++element) {
            const Value value = valueOf(*b, frame, draw, element);
            if (!holds(*t, value.count)) break;
            const uint64_t offset = uint64_t(u.offset) + uint64_t(element) * u.arrayStride;
            if (offset > block.size() || bytes > block.size() - offset) break;
            unsigned char* at = block.data() + offset;
            if (t->components >= 9) {
                const int n = t->components == 9 ? 3 : 4;
                for (int c = 0; c < n; ++c)
                    for (int r = 0; r < n; ++r)
                        store(at + 16 * c + 4 * r, Scalar::Float, value.v[4 * c + r]);
            } else {
                for (int i = 0; i < t->components; ++i) {
                    double x = value.count == 1 ? value.v[0] : i < 3 ? value.v[i] : value.w;
                    store(at + 4 * i, t->scalar, x);
                }
            }
        }
    }
}

} // namespace pl
