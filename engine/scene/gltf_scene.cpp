// glTF 2.0 read with the profile of docs/scenes.md. Everything is flattened to world space in double
// precision here, once, so the GPU renderer and the CPU reference start from the very same numbers.
#include "scene/gltf_scene.h"
#include "core/error.h"
#include "core/huge_pages.h"
#include "core/parallel.h"
#include "core/untrusted_file.h"
#include "scene/gltf_source.h"
#include "core/constants.h"
#include "scene/scene_textures.h"
#include "../../shaders/shared_types.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>

namespace pl {
namespace {

// Collects "FILE: element: problem" for the one error we throw.
struct Checker {
    std::string file;
    [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
        throw Error(file + ": " + element + ": " + problem);
    }
    void finite(double v, const std::string& element) const {
        if (!std::isfinite(v)) fail(element, "is not a finite number");
    }
    void nonNegative(double v, const std::string& element) const {
        finite(v, element);
        if (v < 0.0) fail(element, "is negative (" + std::to_string(v) + ")");
    }
};

std::string indexed(const char* what, size_t i) {
    return std::string(what) + "[" + std::to_string(i) + "]";
}

const tinygltf::Value* member(const tinygltf::Value& object, const char* key) {
    if (!object.IsObject() || !object.Has(key)) return nullptr;
    return &object.Get(key);
}

const tinygltf::Value* phongExtras(const tinygltf::Value& extras) {
    return member(extras, "phong");
}

double number(const Checker& c, const tinygltf::Value& v, const std::string& element) {
    if (!v.IsNumber()) c.fail(element, "must be a number");
    double d = v.GetNumberAsDouble();
    c.finite(d, element);
    return d;
}

glm::dvec3 vec3Value(const Checker& c, const tinygltf::Value& v, const std::string& element) {
    if (!v.IsArray() || v.ArrayLen() != 3) c.fail(element, "must be an array of 3 numbers");
    glm::dvec3 r;
    for (int i = 0; i < 3; ++i)
        r[i] = number(c, v.Get(i), element + "[" + std::to_string(i) + "]");
    return r;
}

glm::dvec3 nonNegativeVec3(const Checker& c, const tinygltf::Value& v, const std::string& element) {
    glm::dvec3 r = vec3Value(c, v, element);
    for (int i = 0; i < 3; ++i)
        c.nonNegative(r[i], element + "[" + std::to_string(i) + "]");
    return r;
}

// ---- accessors -------------------------------------------------------------------------------------------

size_t componentSize(int componentType) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        return 8;
    default:
        return 0;
    }
}

double readComponent(const unsigned char* p, int componentType, bool normalized) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
        int32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    default: {
        double v;
        std::memcpy(&v, p, 8);
        return v;
    }
    }
}

// A bounds-checked view of `count` elements of `elementSize` bytes in one buffer view.
struct ElementSpan {
    const unsigned char* data = nullptr;
    size_t stride = 0;
};

ElementSpan viewSpan(const Checker& c, const tinygltf::Model& m, int viewIndex, size_t offset, size_t count,
                     size_t elementSize, const std::string& element) {
    if (viewIndex < 0 || size_t(viewIndex) >= m.bufferViews.size())
        c.fail(element, "bufferView " + std::to_string(viewIndex) + " does not exist");
    const std::string viewElement = indexed("bufferViews", size_t(viewIndex));
    const tinygltf::BufferView& view = m.bufferViews[size_t(viewIndex)];
    if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size())
        c.fail(viewElement, "buffer " + std::to_string(view.buffer) + " does not exist");
    const tinygltf::Buffer& buffer = m.buffers[size_t(view.buffer)];
    if (view.byteStride != 0 && (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % 4 != 0))
        c.fail(viewElement + ".byteStride",
               std::to_string(view.byteStride) + " is not a multiple of 4 in [4, 252]");
    size_t stride = view.byteStride ? view.byteStride : elementSize;
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
        c.fail(viewElement, "is out of bounds of its buffer");
    // The last element ends at offset + (count - 1) * stride + elementSize, computed without wrapping.
    uint64_t last = 0, end = 0;
    if (count > 0 && (!mulFits(count - 1, stride, last) || !addFits(last, elementSize, end) ||
                      !addFits(end, offset, end) || end > view.byteLength))
        c.fail(element, std::to_string(count) + " elements of " + std::to_string(elementSize) +
                            " bytes are out of bounds of " + viewElement);
    return {buffer.data.data() + view.byteOffset + offset, stride};
}

// Bytes in all the file's buffers: an accessor with no bufferView (zeros, perhaps with sparse values) may not
// hold more elements than that, so that a few bytes of JSON cannot ask for gigabytes of zeros.
size_t bufferBytes(const tinygltf::Model& m) {
    size_t total = 0;
    for (const tinygltf::Buffer& b : m.buffers)
        total += b.data.size();
    return total;
}

// Reads an accessor as doubles, `components` per element, sparse substitution included. Every size is checked
// against the bytes present before anything is allocated.
std::vector<double> readAccessor(const Checker& c, const tinygltf::Model& m, int index, int wantComponents,
                                 const std::string& use) {
    std::string element = use + " (accessors[" + std::to_string(index) + "])";
    if (index < 0 || size_t(index) >= m.accessors.size()) c.fail(use, "accessor does not exist");
    const tinygltf::Accessor& a = m.accessors[size_t(index)];
    int components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    size_t csize = componentSize(a.componentType);
    if (csize == 0 || components <= 0) c.fail(element, "has an unknown component or element type");
    if (wantComponents > 0 && components < wantComponents)
        c.fail(element,
               "has " + std::to_string(components) + " components, needs " + std::to_string(wantComponents));
    const size_t esize = csize * size_t(components);
    uint64_t numbers = 0;
    if (!mulFits(a.count, uint64_t(components), numbers) || numbers > (uint64_t(1) << 40))
        c.fail(element, "count " + std::to_string(a.count) + " overflows");
    ElementSpan base;
    if (a.bufferView >= 0)
        base = viewSpan(c, m, a.bufferView, a.byteOffset, a.count, esize, element);
    else if (a.count > bufferBytes(m))
        c.fail(element, "count " + std::to_string(a.count) + " without a bufferView exceeds the " +
                            std::to_string(bufferBytes(m)) + " bytes of the file's buffers");
    ElementSpan indexSpan, valueSpan;
    size_t sparseCount = 0, isize = 0;
    if (a.sparse.isSparse) {
        if (a.sparse.count < 1 || size_t(a.sparse.count) > a.count)
            c.fail(element + " sparse.count", std::to_string(a.sparse.count) + " is not in [1, count]");
        sparseCount = size_t(a.sparse.count);
        isize = componentSize(a.sparse.indices.componentType);
        if (isize == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
            a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE)
            c.fail(element, "sparse indices have an unknown component type");
        if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
            c.fail(element, "sparse byteOffset is negative");
        indexSpan = viewSpan(c, m, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset),
                             sparseCount, isize, element + " sparse indices");
        valueSpan = viewSpan(c, m, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset),
                             sparseCount, esize, element + " sparse values");
    }

    std::vector<double> out;
    resizeOnHugePages(out, size_t(numbers), 0.0);
    if (base.data)
        for (size_t i = 0; i < a.count; ++i)
            for (int k = 0; k < components; ++k)
                out[i * size_t(components) + size_t(k)] = readComponent(
                    base.data + i * base.stride + size_t(k) * csize, a.componentType, a.normalized);
    for (size_t i = 0; i < sparseCount; ++i) {
        double target = readComponent(indexSpan.data + i * isize, a.sparse.indices.componentType, false);
        if (!(target >= 0 && target < double(a.count))) c.fail(element, "sparse index out of range");
        for (int k = 0; k < components; ++k)
            out[size_t(target) * size_t(components) + size_t(k)] =
                readComponent(valueSpan.data + i * esize + size_t(k) * csize, a.componentType, a.normalized);
    }
    for (double v : out)
        if (!std::isfinite(v)) c.fail(element, "holds a NaN or infinite number");
    if (wantComponents > 0 && components != wantComponents) { // keep the first wantComponents of each element
        std::vector<double> trimmed;
        trimmed.reserve(a.count * size_t(wantComponents));
        for (size_t i = 0; i < a.count; ++i)
            for (int k = 0; k < wantComponents; ++k)
                trimmed.push_back(out[i * size_t(components) + size_t(k)]);
        return trimmed;
    }
    return out;
}

// ---- nodes -----------------------------------------------------------------------------------------------

glm::dmat4 localMatrix(const Checker& c, const tinygltf::Node& node, size_t index) {
    std::string element = indexed("nodes", index);
    if (node.matrix.size() == 16) {
        glm::dmat4 m;
        for (int i = 0; i < 16; ++i) {
            c.finite(node.matrix[size_t(i)], element + ".matrix");
            m[i / 4][i % 4] = node.matrix[size_t(i)];
        }
        return m;
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (node.translation.size() == 3) {
        for (double v : node.translation)
            c.finite(v, element + ".translation");
        t = glm::translate(glm::dmat4(1.0),
                           glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    }
    if (node.rotation.size() == 4) {
        for (double v : node.rotation)
            c.finite(v, element + ".rotation");
        glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        if (glm::length(q) < 1e-12) c.fail(element + ".rotation", "is a zero quaternion");
        r = glm::mat4_cast(glm::normalize(q));
    }
    if (node.scale.size() == 3) {
        for (double v : node.scale)
            c.finite(v, element + ".scale");
        s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    }
    return t * r * s;
}

} // namespace

namespace {

// How a material's textures are addressed: the TEXCOORD_n set and KHR_texture_transform's matrix, applied
// to the draw's coordinates when the scene loads.
struct UvMapping {
    int set = -1; // -1: the material has no texture
    glm::dmat3 transform{1.0};
};

// Finds (or decodes, once per image and color space) the scene texture a glTF texture index stands for;
// -1 where the file's texture cannot be used, with the reason among the warnings.
using TextureLookup = std::function<int(int gltfTexture, bool srgb, const std::string& element)>;

// The glTF side of the scene's textures (scene_textures.h): a glTF texture index and color space to its scene
// texture, each pair made once.
class GltfTextures {
  public:
    GltfTextures(const Checker& c, const tinygltf::Model& model, Scene& scene)
        : c_(c), model_(model), maker_(scene), scene_(scene) {}

    // The scene texture for a glTF texture read as color (sRGB) or data; -1 past kMaxSceneTextures.
    int use(int index, bool srgb, const std::string& element, const std::function<void()>& overCount) {
        if (auto it = made_.find({index, srgb}); it != made_.end()) return it->second;
        if (index < 0 || size_t(index) >= model_.textures.size())
            c_.fail(element + ".index", "texture does not exist");
        const tinygltf::Texture& t = model_.textures[size_t(index)];
        if (t.source < 0 || size_t(t.source) >= model_.images.size())
            c_.fail(indexed("textures", size_t(index)) + ".source", "image does not exist");
        Sampler sampler;
        if (t.sampler >= 0) {
            if (size_t(t.sampler) >= model_.samplers.size())
                c_.fail(indexed("textures", size_t(index)) + ".sampler", "sampler does not exist");
            const tinygltf::Sampler& s = model_.samplers[size_t(t.sampler)];
            sampler = samplerFromGltf(s.magFilter, s.minFilter, s.wrapS, s.wrapT);
        }
        const int made = maker_.add(model_.images[size_t(t.source)].image,
                                    c_.file + ": " + indexed("images", size_t(t.source)), srgb, sampler);
        if (made < 0) overCount();
        return made_[{index, srgb}] = made;
    }
    void decodeAll() { maker_.decodeAll(); }

  private:
    const Checker& c_;
    const tinygltf::Model& model_;
    SceneTextureMaker maker_;
    Scene& scene_;
    std::map<std::pair<int, bool>, int> made_; // (glTF texture, sRGB) -> scene texture
};

// A file's tangent frame turned along with its texture coordinates by a texture transform (docs/scenes.md,
// "Textures"): with u = A^-1 u' for the transform's linear part A, the new tangent is dP/du' = T du/du0' +
// B dv/du0', and the new bitangent's side follows from dP/dv'. B is the file's, sign(w) N x T. Unchanged
// where A is the identity, singular, or the normal is zero.
glm::dvec4 turnedTangent(const glm::dvec4& tangent, const glm::dvec3& normal, const glm::dmat3& transform) {
    const glm::dmat2 a(transform);
    if (a == glm::dmat2(1.0) || glm::length(normal) < 1e-12) return tangent;
    const double det = glm::determinant(a);
    if (!(std::abs(det) > 1e-300)) return tangent;
    const glm::dmat2 inv = glm::inverse(a); // inv[column][row]
    const glm::dvec3 t(tangent), b = glm::cross(normal, t) * (tangent.w < 0 ? -1.0 : 1.0);
    const glm::dvec3 du = t * inv[0][0] + b * inv[0][1], dv = t * inv[1][0] + b * inv[1][1];
    const glm::dvec3 projected = du - normal * glm::dot(normal, du);
    const double len = glm::length(projected);
    if (!(len > 1e-12)) return tangent;
    const glm::dvec3 turned = projected / len;
    return glm::dvec4(turned, glm::dot(glm::cross(normal, turned), dv) < 0 ? -1.0 : 1.0);
}

// Any of tinygltf's texture infos (base color and emissive, occlusion, normal): their texCoord and
// extensions.
template <class Info> UvMapping uvMapping(const Checker& c, const Info& info, const std::string& element) {
    UvMapping uv;
    uv.set = info.texCoord;
    if (auto it = info.extensions.find("KHR_texture_transform"); it != info.extensions.end()) {
        const tinygltf::Value& t = it->second;
        std::string e = element + ".extensions.KHR_texture_transform";
        glm::dvec2 offset(0.0), scale(1.0);
        double rotation = 0.0;
        auto pair = [&](const char* key, glm::dvec2& out) {
            if (const tinygltf::Value* v = member(t, key)) {
                if (!v->IsArray() || v->ArrayLen() != 2)
                    c.fail(e + "." + key, "is not an array of two numbers");
                for (int i = 0; i < 2; ++i) {
                    const std::string at = e + "." + key + "[" + std::to_string(i) + "]";
                    out[i] = number(c, v->Get(i), at);
                    if (std::string problem = texCoordRangeProblem(out[i]); !problem.empty())
                        c.fail(at, problem);
                }
            }
        };
        pair("offset", offset);
        pair("scale", scale);
        if (const tinygltf::Value* v = member(t, "rotation")) rotation = number(c, *v, e + ".rotation");
        if (const tinygltf::Value* v = member(t, "texCoord")) {
            // Compared as a number before any conversion: 1e300 is quoted as written, never as a wrapped int.
            const double set = number(c, *v, e + ".texCoord");
            if (set != 0.0 && set != 1.0) {
                char text[32];
                std::snprintf(text, sizeof text, "%.15g", set);
                c.fail(e + ".texCoord", "TEXCOORD_" + std::string(text) + " is not 0 or 1");
            }
            uv.set = int(set);
        }
        // uv' = T R S uv with R = [cos sin; -sin cos] (rows): the rotation the conformance model
        // TextureTransformTest, Blender, Babylon.js and three.js use. The extension's README prints its
        // transpose (KhronosGroup/glTF issue 1563), which turns textures the other way (docs/scenes.md).
        const double cs = std::cos(rotation), sn = std::sin(rotation);
        glm::dmat3 T(1, 0, 0, 0, 1, 0, offset.x, offset.y, 1), R(cs, -sn, 0, sn, cs, 0, 0, 0, 1),
            S(scale.x, 0, 0, 0, scale.y, 0, 0, 0, 1);
        uv.transform = T * R * S;
    }
    if (uv.set < 0 || uv.set > 1)
        c.fail(element + ".texCoord", "TEXCOORD_" + std::to_string(uv.set) + " is not 0 or 1");
    return uv;
}

Material loadMaterial(const Checker& c, const tinygltf::Material& gm, size_t index,
                      std::vector<std::pair<std::string, std::string>>& warnings, const TextureLookup& lookup,
                      UvMapping& uv) {
    std::string element = indexed("materials", index);
    Material m;
    m.name = gm.name;
    m.doubleSided = gm.doubleSided;
    const auto& base = gm.pbrMetallicRoughness.baseColorFactor;
    for (size_t i = 0; i < 3 && i < base.size(); ++i) {
        c.nonNegative(base[i], element + ".pbrMetallicRoughness.baseColorFactor[" + std::to_string(i) + "]");
        m.diffuse[int(i)] = base[i];
    }
    for (size_t i = 0; i < 3 && i < gm.emissiveFactor.size(); ++i) {
        c.nonNegative(gm.emissiveFactor[i], element + ".emissiveFactor[" + std::to_string(i) + "]");
        m.emissive[int(i)] = gm.emissiveFactor[i];
    }
    if (auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end())
        if (const tinygltf::Value* strength = member(it->second, "emissiveStrength")) {
            double k = number(c, *strength,
                              element + ".extensions.KHR_materials_emissive_strength.emissiveStrength");
            c.nonNegative(k, element + ".extensions.KHR_materials_emissive_strength.emissiveStrength");
            m.emissive *= k;
        }
    if (base.size() == 4) {
        c.nonNegative(base[3], element + ".pbrMetallicRoughness.baseColorFactor[3]");
        m.alpha = std::min(base[3], 1.0);
    }
    if (gm.alphaMode == "MASK")
        m.alphaMode = AlphaMode::Mask;
    else if (gm.alphaMode == "BLEND")
        m.alphaMode = AlphaMode::Blend;
    else if (!gm.alphaMode.empty() && gm.alphaMode != "OPAQUE")
        c.fail(element + ".alphaMode", "'" + gm.alphaMode + "' is not OPAQUE, MASK or BLEND");
    c.nonNegative(gm.alphaCutoff, element + ".alphaCutoff");
    m.alphaCutoff = gm.alphaCutoff;
    // The maps: one texture coordinate set and transform per material (that of the base color, else the
    // emissive's); a map that wants another is drawn with it, and says so.
    const tinygltf::TextureInfo& baseInfo = gm.pbrMetallicRoughness.baseColorTexture;
    const tinygltf::TextureInfo& emissiveInfo = gm.emissiveTexture;
    if (baseInfo.index >= 0) {
        std::string e = element + ".pbrMetallicRoughness.baseColorTexture";
        m.baseColorTexture = lookup(baseInfo.index, true, e);
        if (m.baseColorTexture >= 0) uv = uvMapping(c, baseInfo, e);
    }
    // A map after the base color: its texture, and the material's coordinates if it is the first map.
    auto laterMap = [&](const auto& info, bool srgb, const std::string& e) {
        if (info.index < 0) return -1;
        int made = lookup(info.index, srgb, e);
        UvMapping own = uvMapping(c, info, e);
        if (made >= 0 && uv.set < 0)
            uv = own;
        else if (made >= 0 && (own.set != uv.set || own.transform != uv.transform))
            warnings.push_back(
                {"uv", e + ": uses other texture coordinates than the base color's; drawn with those"});
        return made;
    };
    m.emissiveTexture = laterMap(emissiveInfo, true, element + ".emissiveTexture");
    // An emissive factor only scales its texture, and alone would paint the whole surface with it
    // (DamagedHelmet's factor 1 turns it white): without a usable texture, it goes too.
    if (emissiveInfo.index >= 0 && m.emissiveTexture < 0) m.emissive = glm::dvec3(0.0);
    // Data maps, linear: occlusion on the ambient term, tangent-space normals.
    m.occlusionTexture = laterMap(gm.occlusionTexture, false, element + ".occlusionTexture");
    m.occlusionStrength = std::clamp(gm.occlusionTexture.strength, 0.0, 1.0);
    c.finite(gm.occlusionTexture.strength, element + ".occlusionTexture.strength");
    m.normalTexture = laterMap(gm.normalTexture, false, element + ".normalTexture");
    c.finite(gm.normalTexture.scale, element + ".normalTexture.scale");
    m.normalScale = gm.normalTexture.scale;
    m.ambient = m.diffuse;
    m.specular = glm::dvec3(0.5);
    m.shininess = 30.0;
    m.unlit = gm.extensions.count("KHR_materials_unlit") > 0;
    for (const auto& [ext, value] : gm.extensions)
        if (ext != "KHR_materials_unlit" && ext != "KHR_materials_emissive_strength")
            warnings.push_back(
                {ext, element + ": " + ext + " is not part of phonglab's material model; ignored"});
    if (const tinygltf::Value* phong = phongExtras(gm.extras)) {
        std::string p = element + ".extras.phong";
        if (const auto* v = member(*phong, "emissive")) m.emissive = nonNegativeVec3(c, *v, p + ".emissive");
        if (const auto* v = member(*phong, "ambient")) m.ambient = nonNegativeVec3(c, *v, p + ".ambient");
        if (const auto* v = member(*phong, "diffuse")) m.diffuse = nonNegativeVec3(c, *v, p + ".diffuse");
        if (const auto* v = member(*phong, "specular")) m.specular = nonNegativeVec3(c, *v, p + ".specular");
        if (const auto* v = member(*phong, "shininess")) {
            m.shininess = number(c, *v, p + ".shininess");
            c.nonNegative(m.shininess, p + ".shininess");
        }
    }
    return m;
}

void setCone(const Checker& c, Light& l, double inner, double outer, const std::string& element) {
    c.nonNegative(inner, element + ".innerConeAngle");
    c.nonNegative(outer, element + ".outerConeAngle");
    if (outer > kPi / 2) c.fail(element + ".outerConeAngle", std::to_string(outer) + " is greater than pi/2");
    if (inner > outer) c.fail(element + ".innerConeAngle", "is greater than outerConeAngle");
    l.innerCone = inner;
    l.outerCone = outer;
}

Light loadLight(const Checker& c, const tinygltf::Light& gl, size_t index, const glm::dmat4& world,
                const std::string& nodeElement) {
    std::string element = indexed("lights", index);
    Light l;
    l.name = gl.name;
    glm::dvec3 color(1.0);
    for (size_t i = 0; i < 3 && i < gl.color.size(); ++i) {
        c.nonNegative(gl.color[i], element + ".color[" + std::to_string(i) + "]");
        color[int(i)] = gl.color[i];
    }
    c.nonNegative(gl.intensity, element + ".intensity");
    l.intensity = color * gl.intensity;
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(l.intensity[i])) c.fail(element + ".intensity", "color * intensity is not finite");
    if (gl.type == "point")
        l.type = LightType::Point;
    else if (gl.type == "spot")
        l.type = LightType::Spot;
    else if (gl.type == "directional")
        l.type = LightType::Directional;
    else
        c.fail(element + ".type", "'" + gl.type + "' is not point, spot or directional");
    c.nonNegative(gl.range, element + ".range");
    l.range = l.type == LightType::Directional ? 0.0 : gl.range;
    if (l.type == LightType::Spot)
        setCone(c, l, gl.spot.innerConeAngle, gl.spot.outerConeAngle, element + ".spot");
    if (const tinygltf::Value* phong = phongExtras(gl.extras)) {
        if (const auto* v = member(*phong, "attenuation")) {
            l.attenuation = nonNegativeVec3(c, *v, element + ".extras.phong.attenuation");
            if (l.attenuation == glm::dvec3(0.0))
                c.fail(element + ".extras.phong.attenuation", "is all zero [0, 0, 0]");
        }
        // A point light may carry the cone it gets when the viewer's F turns it into a spot (docs/scenes.md).
        if (const auto* cone = member(*phong, "spot"); cone && l.type == LightType::Point) {
            std::string coneElement = element + ".extras.phong.spot";
            if (!cone->IsObject()) c.fail(coneElement, "is not an object");
            auto angle = [&](const char* name, double fallback) {
                const auto* a = member(*cone, name);
                return a ? number(c, *a, coneElement + "." + name) : fallback;
            };
            setCone(c, l, angle("innerConeAngle", 0.0), angle("outerConeAngle", kPi / 4), coneElement);
        }
    }
    l.position = glm::dvec3(world[3]);
    glm::dvec3 dir = glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0);
    double len = glm::length(dir);
    if (!std::isfinite(len) || len < 1e-12)
        c.fail(nodeElement, "gives " + element + " a zero-length direction (its transform collapses -Z)");
    l.direction = dir / len;
    return l;
}

Camera loadCamera(const Checker& c, const tinygltf::Camera& gc, size_t index, const glm::dmat4& world) {
    std::string element = indexed("cameras", index);
    Camera cam;
    cam.position = glm::dvec3(world[3]);
    // The camera's frame is its node's rotation; any scale is removed, as glTF says cameras ignore it.
    glm::dmat3 m(world);
    for (int i = 0; i < 3; ++i) {
        double len = glm::length(m[i]);
        if (!std::isfinite(len) || len < 1e-12) c.fail(element, "its node's transform is degenerate");
        m[i] /= len;
    }
    cam.rotation = m;
    if (gc.type == "perspective") {
        const auto& p = gc.perspective;
        c.finite(p.yfov, element + ".perspective.yfov");
        c.finite(p.znear, element + ".perspective.znear");
        c.finite(p.zfar, element + ".perspective.zfar");
        if (p.yfov <= 0 || p.yfov >= kPi) c.fail(element + ".perspective.yfov", "must be in (0, pi)");
        if (p.znear <= 0) c.fail(element + ".perspective.znear", "must be positive");
        if (p.zfar != 0 && p.zfar <= p.znear)
            c.fail(element + ".perspective.zfar", "must be greater than znear");
        cam.yfov = p.yfov;
        cam.znear = p.znear;
        cam.zfar = p.zfar > 0 ? p.zfar : INFINITY;
    } else if (gc.type == "orthographic") {
        const auto& o = gc.orthographic;
        for (double v : {o.xmag, o.ymag, o.znear, o.zfar})
            c.finite(v, element + ".orthographic");
        if (o.xmag == 0 || o.ymag == 0) c.fail(element + ".orthographic", "xmag and ymag must not be zero");
        if (o.znear < 0 || o.zfar <= o.znear) c.fail(element + ".orthographic", "needs 0 <= znear < zfar");
        cam.orthographic = true;
        cam.xmag = o.xmag;
        cam.ymag = o.ymag;
        cam.znear = o.znear;
        cam.zfar = o.zfar;
    } else {
        c.fail(element + ".type", "'" + gc.type + "' is not perspective or orthographic");
    }
    return cam;
}

// One vertex attribute of a primitive, `components` numbers per vertex, which must be one per POSITION; empty
// where the primitive has none.
std::vector<double> readAttribute(const Checker& c, const tinygltf::Model& m, const tinygltf::Primitive& prim,
                                  const std::string& name, int components, size_t vertexCount,
                                  const std::string& element) {
    auto it = prim.attributes.find(name);
    if (it == prim.attributes.end()) return {};
    const std::string where = element + ".attributes." + name;
    std::vector<double> values = readAccessor(c, m, it->second, components, where);
    if (values.size() / size_t(components) != vertexCount) c.fail(where, "count differs from POSITION");
    return values;
}

void requireFinite(const Checker& c, const std::vector<double>& values, const std::string& where) {
    for (double v : values)
        if (!std::isfinite(v)) c.fail(where, "holds a value that is not finite");
}

// A primitive's attributes as the file gives them, checked; texture coordinates and tangents only where its
// material has textures.
struct PrimitiveAttributes {
    std::vector<double> positions, normals, colors, texCoords, tangents;
    size_t vertexCount = 0;
};

PrimitiveAttributes readAttributes(const Checker& c, const tinygltf::Model& m,
                                   const tinygltf::Primitive& prim, const std::string& element,
                                   const UvMapping& uv) {
    PrimitiveAttributes a;
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) c.fail(element + ".attributes", "has no POSITION");
    a.positions = readAccessor(c, m, pos->second, 3, element + ".attributes.POSITION");
    a.vertexCount = a.positions.size() / 3;
    a.normals = readAttribute(c, m, prim, "NORMAL", 3, a.vertexCount, element);
    a.colors = readAttribute(c, m, prim, "COLOR_0", 3, a.vertexCount, element);
    for (double v : a.colors)
        if (v < 0) c.fail(element + ".attributes.COLOR_0", "holds a negative value");
    if (uv.set >= 0) {
        const std::string name = "TEXCOORD_" + std::to_string(uv.set);
        if (!prim.attributes.count(name))
            c.fail(element + ".attributes", "has no " + name + " for its material's textures");
        a.texCoords = readAttribute(c, m, prim, name, 2, a.vertexCount, element);
        requireFinite(c, a.texCoords, element + ".attributes." + name);
        a.tangents = readAttribute(c, m, prim, "TANGENT", 4, a.vertexCount, element);
        requireFinite(c, a.tangents, element + ".attributes.TANGENT");
    }
    return a;
}

// The primitive's corners as indices into its vertices (0, 1, 2, ... without an index accessor), after the
// scene's triangle budget is checked from the accessor's count.
std::vector<uint32_t> readIndices(const Checker& c, const tinygltf::Model& m, const tinygltf::Primitive& prim,
                                  const std::string& element, size_t vertexCount, const Scene& scene) {
    const size_t corners = prim.indices >= 0 && size_t(prim.indices) < m.accessors.size()
                               ? m.accessors[size_t(prim.indices)].count
                               : vertexCount;
    if (corners / 3 > kMaxSceneTriangles - scene.triangleCount())
        c.fail(element, "brings the scene past " + std::to_string(kMaxSceneTriangles) +
                            " triangles, phonglab's limit");
    std::vector<uint32_t> indices;
    if (prim.indices < 0) {
        indices.resize(vertexCount);
        for (uint32_t i = 0; i < vertexCount; ++i)
            indices[i] = i;
        return indices;
    }
    if (size_t(prim.indices) < m.accessors.size()) {
        int type = m.accessors[size_t(prim.indices)].componentType;
        if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            c.fail(element + ".indices", "must be unsigned 8, 16 or 32-bit integers");
    }
    // The common case straight from its bytes: a big mesh's indices as doubles were 8 bytes more a corner.
    const tinygltf::Accessor* accessor =
        size_t(prim.indices) < m.accessors.size() ? &m.accessors[size_t(prim.indices)] : nullptr;
    if (accessor && !accessor->sparse.isSparse && accessor->bufferView >= 0 && !accessor->normalized &&
        accessor->type == TINYGLTF_TYPE_SCALAR && accessor->count <= (uint64_t(1) << 40)) {
        const tinygltf::Accessor& ia = *accessor;
        const size_t csize = componentSize(ia.componentType);
        const ElementSpan span =
            viewSpan(c, m, ia.bufferView, ia.byteOffset, ia.count, csize,
                     element + ".indices (accessors[" + std::to_string(prim.indices) + "])");
        resizeOnHugePages(indices, ia.count);
        for (size_t i = 0; i < ia.count; ++i) {
            const unsigned char* at = span.data + i * span.stride;
            uint32_t v = csize == 1 ? *at : 0;
            if (csize == 2) {
                uint16_t v16;
                std::memcpy(&v16, at, 2);
                v = v16;
            } else if (csize == 4) {
                std::memcpy(&v, at, 4);
            }
            if (v >= vertexCount)
                c.fail(element + ".indices", "index " + std::to_string(v) + " is out of range");
            indices[i] = v;
        }
        return indices;
    }
    const std::vector<double> idx = readAccessor(c, m, prim.indices, 1, element + ".indices");
    reserveOnHugePages(indices, idx.size());
    for (double v : idx) {
        if (!(v >= 0 && v < double(vertexCount))) {
            char text[64];
            std::snprintf(text, sizeof text, "index %.0f is out of range", v);
            c.fail(element + ".indices", text);
        }
        indices.push_back(uint32_t(v));
    }
    return indices;
}

// The primitive's vertices and normals in the world, on every core: the normals by the inverse transpose,
// unit, a zero one kept zero (the shader's fallback).
void toWorld(const PrimitiveAttributes& a, const glm::dmat4& world, std::vector<glm::dvec3>& positions,
             std::vector<glm::dvec3>& normals) {
    const std::vector<double>&p = a.positions, &n = a.normals;
    const glm::dmat3 normalMatrix = glm::inverseTranspose(glm::dmat3(world));
    resizeOnHugePages(positions, a.vertexCount);
    resizeOnHugePages(normals, n.empty() ? 0 : a.vertexCount);
    forEachChunk(a.vertexCount, kParallelGrain, [&](size_t begin, size_t end) {
        for (size_t v = begin; v < end; ++v) {
            positions[v] = glm::dvec3(world * glm::dvec4(p[3 * v], p[3 * v + 1], p[3 * v + 2], 1.0));
            if (n.empty()) continue;
            glm::dvec3 wn = normalMatrix * glm::dvec3(n[3 * v], n[3 * v + 1], n[3 * v + 2]);
            double len = glm::length(wn);
            normals[v] = len > 1e-12 ? wn / len : glm::dvec3(0.0);
        }
    });
}

// A triangle's unit face normal from its corners in the world, +Z where it has no area.
glm::dvec3 faceNormal(const std::vector<glm::dvec3>& world, const std::array<uint32_t, 3>& corner) {
    const glm::dvec3& w0 = world[corner[0]];
    const glm::dvec3 face = glm::cross(world[corner[1]] - w0, world[corner[2]] - w0);
    const double length = glm::length(face);
    return length > 0 && std::isfinite(length) ? face / length : glm::dvec3(0.0, 0.0, 1.0);
}

void addPrimitive(const Checker& c, const tinygltf::Model& m, const tinygltf::Primitive& prim,
                  const std::string& element, const glm::dmat4& world, uint32_t material, const UvMapping& uv,
                  Scene& scene) {
    const PrimitiveAttributes a = readAttributes(c, m, prim, element, uv);
    const size_t vertexCount = a.vertexCount;
    const std::vector<double>&n = a.normals, &col = a.colors, &tc = a.texCoords, &tg = a.tangents;
    if (uv.set >= 0 && scene.texCoords.size() < scene.positions.size())
        scene.texCoords.resize(scene.positions.size());
    if (!tg.empty() && scene.tangents.size() < scene.positions.size())
        scene.tangents.resize(scene.positions.size());
    // Scene::texCoords holds one per vertex once any draw has textures (zeros for the draws without).
    const bool keepTexCoords = uv.set >= 0 || !scene.texCoords.empty();
    const bool keepTangents = !tg.empty() || !scene.tangents.empty();
    const std::vector<uint32_t> indices = readIndices(c, m, prim, element, vertexCount, scene);
    const size_t triangles = indices.size() / 3;
    // With normals the file's vertices are shared among its triangles; without, each corner is its own vertex
    // whose normal is its triangle's face normal.
    const bool shareVertices = !n.empty();
    // Room for the primitive, grown geometrically across primitives, only now that its accessors were read:
    // their counts are backed by the bytes really there (a file cannot make this reserve).
    auto grow = [](auto& v, size_t extra) {
        const size_t need = v.size() + extra;
        if (need > v.capacity()) reserveOnHugePages(v, std::max(need, 2 * v.capacity()));
    };
    const size_t newVertices = shareVertices ? std::min(vertexCount, 3 * triangles) : 3 * triangles;
    grow(scene.positions, newVertices);
    grow(scene.normals, newVertices);
    grow(scene.indices, 3 * triangles);
    grow(scene.faceNormals, triangles);
    // Vertex colors, texture coordinates and tangents are kept per vertex once any primitive has them; the
    // vertices before it get white, zero and zero.
    if (!col.empty() && scene.colors.empty()) scene.colors.assign(scene.positions.size(), glm::dvec3(1.0));
    const bool keepColors = !col.empty() || !scene.colors.empty();
    glm::dmat3 m3(world);
    bool mirrored = glm::determinant(m3) < 0.0; // glTF: a mirroring transform flips the winding
    // Each of the file's vertices to the world once: the triangles below take their corners from here.
    std::vector<glm::dvec3> worldPositions, worldNormals;
    toWorld(a, world, worldPositions, worldNormals);
    const size_t firstNewVertex = scene.positions.size();
    auto addVertex = [&](size_t v, const glm::dvec3& normal) {
        scene.positions.push_back(worldPositions[v]);
        scene.normals.push_back(normal);
        if (keepColors)
            scene.colors.push_back(col.empty() ? glm::dvec3(1.0)
                                               : glm::dvec3(col[3 * v], col[3 * v + 1], col[3 * v + 2]));
        if (keepTangents) {
            glm::dvec4 tangent(0.0);
            if (!tg.empty()) {
                // Tangents turn with the node's matrix (not its inverse transpose); a mirror flips the
                // bitangent's side.
                glm::dvec3 wt = m3 * glm::dvec3(tg[4 * v], tg[4 * v + 1], tg[4 * v + 2]);
                double len = glm::length(wt);
                if (len > 1e-12)
                    tangent = turnedTangent(
                        glm::dvec4(wt / len, (tg[4 * v + 3] < 0 ? -1.0 : 1.0) * (mirrored ? -1.0 : 1.0)),
                        normal, uv.transform);
            }
            scene.tangents.push_back(tangent);
        }
        if (keepTexCoords) {
            const glm::dvec2 coord =
                tc.empty() ? glm::dvec2(0.0)
                           : glm::dvec2(uv.transform * glm::dvec3(tc[2 * v], tc[2 * v + 1], 1.0));
            for (int k = 0; k < 2; ++k)
                if (std::string problem = texCoordRangeProblem(coord[k]); !problem.empty())
                    c.fail(element + ".attributes.TEXCOORD_" + std::to_string(uv.set) + "[" +
                               std::to_string(v) + "]",
                           (uv.transform == glm::dmat3(1.0) ? "" : "after KHR_texture_transform, ") +
                               problem);
            scene.texCoords.push_back(coord);
        }
        return uint32_t(scene.positions.size() - 1);
    };
    // The scene's vertex for each of the file's, made when a triangle first uses it: vertices no triangle
    // uses are not kept.
    constexpr uint32_t kNone = UINT32_MAX;
    std::vector<uint32_t> sceneVertex;
    resizeOnHugePages(sceneVertex, shareVertices ? vertexCount : 0, kNone);
    Draw draw;
    draw.material = material;
    draw.firstIndex = uint32_t(scene.indices.size());
    auto cornersOf = [&](size_t t) {
        std::array<uint32_t, 3> corner = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
        if (mirrored) std::swap(corner[1], corner[2]); // keeps the provoking (first) vertex
        return corner;
    };
    // Each triangle's face normal on its own, so on every core; then its corners in order, which share the
    // scene's vertices as they come.
    const size_t firstFace = scene.faceNormals.size();
    resizeOnHugePages(scene.faceNormals, firstFace + triangles);
    forEachChunk(triangles, kParallelGrain, [&](size_t begin, size_t end) {
        for (size_t t = begin; t < end; ++t)
            scene.faceNormals[firstFace + t] = faceNormal(worldPositions, cornersOf(t));
    });
    for (size_t t = 0; t < triangles; ++t) {
        const glm::dvec3& face = scene.faceNormals[firstFace + t];
        for (uint32_t v : cornersOf(t)) {
            if (!shareVertices) {
                scene.indices.push_back(addVertex(v, face));
                continue;
            }
            if (sceneVertex[v] == kNone) sceneVertex[v] = addVertex(v, worldNormals[v]);
            scene.indices.push_back(sceneVertex[v]);
        }
    }
    draw.indexCount = uint32_t(scene.indices.size()) - draw.firstIndex;
    for (size_t v = firstNewVertex; v < scene.positions.size(); ++v)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(scene.positions[v][k]))
                c.fail(element, "transformed positions are not finite");
    if (draw.indexCount > 0) scene.draws.push_back(draw);
}

} // namespace

namespace {

// glTF requires a tree: every node has at most one parent and a scene's roots have none. Checked before the
// walk, so that it visits each node once: no file can make it exponential or recursive.
void checkTree(const Checker& c, const tinygltf::Model& model, const tinygltf::Scene& gs, size_t sceneIndex) {
    std::vector<int> parent(model.nodes.size(), -1);
    for (size_t ni = 0; ni < model.nodes.size(); ++ni)
        for (int child : model.nodes[ni].children) {
            if (child < 0 || size_t(child) >= model.nodes.size())
                c.fail(indexed("nodes", ni) + ".children",
                       "node " + std::to_string(child) + " does not exist");
            if (parent[size_t(child)] == int(ni))
                c.fail(indexed("nodes", size_t(child)),
                       "is listed twice among the children of " + indexed("nodes", ni));
            if (parent[size_t(child)] >= 0)
                c.fail(indexed("nodes", size_t(child)), "is the child of more than one parent (" +
                                                            indexed("nodes", size_t(parent[size_t(child)])) +
                                                            " and " + indexed("nodes", ni) +
                                                            "); glTF requires a tree");
            parent[size_t(child)] = int(ni);
        }
    std::vector<bool> isRoot(model.nodes.size(), false);
    for (int root : gs.nodes) {
        if (root < 0 || size_t(root) >= model.nodes.size())
            c.fail(indexed("scenes", sceneIndex) + ".nodes",
                   "node " + std::to_string(root) + " does not exist");
        if (isRoot[size_t(root)])
            c.fail(indexed("nodes", size_t(root)), "is listed twice as a root of the scene");
        isRoot[size_t(root)] = true;
        if (parent[size_t(root)] >= 0) {
            // Walking up from a node with one parent each either ends at a parentless node or loops.
            size_t up = size_t(root);
            for (size_t steps = 0; steps <= model.nodes.size() && parent[up] >= 0; ++steps) {
                up = size_t(parent[up]);
                if (up == size_t(root)) c.fail(indexed("nodes", up), "is its own ancestor (a cycle)");
            }
            c.fail(indexed("nodes", size_t(root)), "is a root of the scene but the child of " +
                                                       indexed("nodes", size_t(parent[size_t(root)])));
        }
    }
}

// extras.phong.analytic.sphere of a mesh node: the true sphere its first draw approximates (--analytic).
void addAnalyticSphere(const Checker& c, const tinygltf::Node& node, size_t ni, const glm::dmat4& world,
                       uint32_t firstDraw, Scene& scene) {
    const tinygltf::Value* phong = phongExtras(node.extras);
    const tinygltf::Value* analytic = phong ? member(*phong, "analytic") : nullptr;
    const tinygltf::Value* sphere = analytic ? member(*analytic, "sphere") : nullptr;
    if (!sphere) return;
    std::string e = indexed("nodes", ni) + ".extras.phong.analytic.sphere";
    const auto* center = member(*sphere, "center");
    const auto* radius = member(*sphere, "radius");
    if (!center || !radius) c.fail(e, "needs center and radius");
    AnalyticSphere s;
    s.center = glm::dvec3(world * glm::dvec4(vec3Value(c, *center, e + ".center"), 1.0));
    double scale = std::cbrt(std::abs(glm::determinant(glm::dmat3(world))));
    s.radius = number(c, *radius, e + ".radius") * scale;
    if (s.radius <= 0) c.fail(e + ".radius", "must be positive");
    if (scene.draws.size() > firstDraw) {
        s.draw = firstDraw;
        scene.spheres.push_back(s);
    }
}

// Every node of the scene with its world matrix, depth first in the file's order, with an explicit stack: a
// legal hierarchy may be as deep as it has nodes (checkTree made sure it is one).
void walkNodes(const Checker& c, const tinygltf::Model& model, const tinygltf::Scene& gs,
               const std::function<void(size_t node, const glm::dmat4& world)>& visit) {
    struct Pending {
        size_t node;
        glm::dmat4 parentWorld;
    };
    std::vector<Pending> stack;
    for (auto root = gs.nodes.rbegin(); root != gs.nodes.rend(); ++root)
        stack.push_back({size_t(*root), glm::dmat4(1.0)});
    while (!stack.empty()) {
        Pending p = stack.back();
        stack.pop_back();
        glm::dmat4 world = p.parentWorld * localMatrix(c, model.nodes[p.node], p.node);
        for (int k = 0; k < 16; ++k)
            if (!std::isfinite(world[k / 4][k % 4]))
                c.fail(indexed("nodes", p.node), "world transform is not finite");
        visit(p.node, world);
        const std::vector<int>& children = model.nodes[p.node].children;
        for (auto child = children.rbegin(); child != children.rend(); ++child)
            stack.push_back({size_t(*child), world});
    }
}

// The profile, applied to a parsed model. `path` names the file in errors.
Scene flatten(const std::string& path, const tinygltf::Model& model, const LoadOptions& options) {
    Checker c{path};
    // The extensions phonglab draws as the profile says (docs/scenes.md); a file that requires another fails.
    static const std::set<std::string> supported = {"KHR_lights_punctual", "KHR_materials_unlit",
                                                    "KHR_materials_emissive_strength",
                                                    "KHR_texture_transform"};
    for (const std::string& ext : model.extensionsRequired)
        if (!supported.count(ext)) c.fail("extensionsRequired", ext + " is not supported by phonglab");

    Scene scene;
    scene.path = path;
    std::set<std::string> warned;
    auto warnOnce = [&](const std::string& key, const std::string& text) {
        if (warned.insert(key).second) scene.warnings.push_back(path + ": " + text);
    };
    if (!model.skins.empty())
        warnOnce("skins", "skins are outside phonglab's profile; the bind pose is drawn");
    if (!model.animations.empty())
        warnOnce("animations", "animations are outside phonglab's profile; ignored");

    scene.materials.reserve(model.materials.size() + 1);
    std::vector<std::pair<std::string, std::string>> materialWarnings; // (what is ignored, the line)
    GltfTextures textures(c, model, scene);
    TextureLookup lookup = [&](int index, bool srgb, const std::string& element) {
        return textures.use(index, srgb, element, [&] {
            warnOnce("textureCount",
                     "more than " + std::to_string(kMaxSceneTextures) + " textures; the rest are not drawn");
        });
    };
    std::vector<UvMapping> uvOf(model.materials.size());
    for (size_t i = 0; i < model.materials.size(); ++i)
        scene.materials.push_back(loadMaterial(c, model.materials[i], i, materialWarnings, lookup, uvOf[i]));
    textures.decodeAll();
    for (const auto& [key, text] : materialWarnings)
        warnOnce(key, text);
    const uint32_t defaultMaterialIndex = uint32_t(scene.materials.size());
    scene.materials.push_back(defaultMaterial());

    if (model.scenes.empty()) c.fail("scenes", "the file has no scene");
    size_t sceneIndex = model.defaultScene >= 0 ? size_t(model.defaultScene) : 0;
    if (sceneIndex >= model.scenes.size()) c.fail("scene", "the default scene does not exist");
    const tinygltf::Scene& gs = model.scenes[sceneIndex];
    if (const tinygltf::Value* phong = phongExtras(gs.extras))
        if (const auto* v = member(*phong, "ambient"))
            scene.ambient = nonNegativeVec3(c, *v, indexed("scenes", sceneIndex) + ".extras.phong.ambient");

    checkTree(c, model, gs, sceneIndex);

    int camerasSeen = 0;
    auto visit = [&](size_t ni, const glm::dmat4& world) {
        const tinygltf::Node& node = model.nodes[ni];
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= model.meshes.size())
                c.fail(indexed("nodes", ni) + ".mesh", "does not exist");
            const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
            uint32_t firstDraw = uint32_t(scene.draws.size());
            for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
                const tinygltf::Primitive& prim = mesh.primitives[pi];
                std::string element = indexed("meshes", size_t(node.mesh)) + indexed(".primitives", pi);
                if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
                    warnOnce("mode", element + ": primitive mode " + std::to_string(prim.mode) +
                                         " is not triangles; such primitives are skipped");
                    continue;
                }
                if (!prim.targets.empty()) warnOnce("morph", element + ": morph targets are ignored");
                if (prim.material >= 0 && size_t(prim.material) >= model.materials.size())
                    c.fail(element + ".material", "does not exist");
                uint32_t material = prim.material >= 0 ? uint32_t(prim.material) : defaultMaterialIndex;
                const UvMapping uv = prim.material >= 0 ? uvOf[size_t(prim.material)] : UvMapping{};
                addPrimitive(c, model, prim, element, world, material, uv, scene);
            }
            addAnalyticSphere(c, node, ni, world, firstDraw, scene);
        }
        if (node.camera >= 0) {
            if (size_t(node.camera) >= model.cameras.size())
                c.fail(indexed("nodes", ni) + ".camera", "does not exist");
            int wanted = options.cameraIndex < 0 ? 0 : options.cameraIndex;
            if (camerasSeen == wanted) {
                scene.camera = loadCamera(c, model.cameras[size_t(node.camera)], size_t(node.camera), world);
                scene.hasCamera = true;
            }
            ++camerasSeen;
        }
        if (auto it = node.extensions.find("KHR_lights_punctual"); it != node.extensions.end()) {
            const tinygltf::Value* li = member(it->second, "light");
            if (!li || !li->IsInt() || li->Get<int>() < 0 || size_t(li->Get<int>()) >= model.lights.size())
                c.fail(indexed("nodes", ni) + ".extensions.KHR_lights_punctual.light",
                       "does not name a light");
            size_t lightIndex = size_t(li->Get<int>());
            scene.lights.push_back(
                loadLight(c, model.lights[lightIndex], lightIndex, world, indexed("nodes", ni)));
        }
    };
    // Validate every light of the file, used or not, so a bad value never hides behind a missing node.
    for (size_t i = 0; i < model.lights.size(); ++i)
        loadLight(c, model.lights[i], i, glm::dmat4(1.0), "");
    walkNodes(c, model, gs, visit);
    if (scene.lights.size() > PL_MAX_LIGHTS)
        c.fail("extensions.KHR_lights_punctual", std::to_string(scene.lights.size()) + " lights; at most " +
                                                     std::to_string(PL_MAX_LIGHTS) + " are supported");
    if (options.cameraIndex >= 0 && options.cameraIndex >= camerasSeen)
        throw Error(path + ": --camera " + std::to_string(options.cameraIndex) + ": the scene has " +
                    std::to_string(camerasSeen) + " camera(s)");
    return scene;
}

} // namespace

Scene readGltf(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
               const LoadOptions& options) {
    GltfInput in;
    in.name = name;
    in.sceneDir = confinementRoot(baseDir);
    in.root = options.assetRoot.empty() ? in.sceneDir : confinementRoot(options.assetRoot);
    return flatten(name, parseGltf(in, data, size), options);
}

} // namespace pl
