#include "obj_scene.h"
#include "error.h"
#include "untrusted_file.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>

namespace pl {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& element, const std::string& problem) {
    throw Error(name + ": " + element + ": " + problem);
}

// Opens the .mtl files an OBJ names, inside the allowed folder only. A missing .mtl is a warning, as in the
// lab framework (its plane50.obj names one that was never shipped); one that leaves the folder is an error.
struct ConfinedMaterials : tinyobj::MaterialReader {
    std::string name, sceneDir, root;
    std::vector<std::string>* warnings = nullptr;
    std::string refused;

    bool operator()(const std::string& matId, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
        std::string problem;
        std::string path = resolveInside(root, sceneDir, matId, problem);
        if (problem == "does not exist in the scene's folder") {
            warnings->push_back(name + ": mtllib '" + matId + "' " + problem +
                                "; the default material is used");
            return false;
        }
        if (!problem.empty()) {
            refused = "mtllib '" + matId + "' " + problem;
            return false;
        }
        std::vector<unsigned char> bytes = readUntrustedFile(path);
        std::istringstream text(std::string(bytes.begin(), bytes.end()));
        tinyobj::LoadMtl(matMap, materials, &text, warn, err);
        return true;
    }
};

glm::dvec3 color(const std::string& name, const tinyobj::real_t* rgb, const std::string& element) {
    glm::dvec3 c(rgb[0], rgb[1], rgb[2]);
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(c[k]) || c[k] < 0)
            fail(name, element, "component " + std::to_string(k) + " is negative or not finite");
    return c;
}

Material material(const std::string& name, const tinyobj::material_t& m, std::vector<std::string>& warnings) {
    const std::string element = "material '" + m.name + "'";
    Material out;
    out.name = m.name;
    out.ambient = color(name, m.ambient, element + " Ka");
    out.diffuse = color(name, m.diffuse, element + " Kd");
    out.specular = color(name, m.specular, element + " Ks");
    out.emissive = color(name, m.emission, element + " Ke");
    out.shininess = m.shininess;
    if (!std::isfinite(out.shininess) || out.shininess < 0)
        fail(name, element + " Ns", "is negative or not finite");
    if (!m.diffuse_texname.empty())
        warnings.push_back(name + ": " + element + ": map_Kd '" + m.diffuse_texname +
                           "' is not drawn (textures are not supported yet); Kd alone is used");
    if (!std::isfinite(m.dissolve) || m.dissolve < 0 || m.dissolve > 1)
        fail(name, element + " d", "is not in [0, 1]");
    if (m.dissolve < 1)
        warnings.push_back(name + ": " + element + ": d " + std::to_string(m.dissolve) +
                           " (transparency) is not drawn; the material is opaque");
    return out;
}

// The text without its `vw` (skin weight) lines, which phonglab does not use and which tinyobjloader casts to
// int without a range check (undefined behaviour for 2.4e24, the OBJ fuzzer's find). Lines end at \n or \r,
// as tinyobjloader ends them (the fuzzer's second find); the separators are kept as they were.
std::string withoutSkinWeights(const std::string& name, const std::vector<unsigned char>& bytes,
                               std::vector<std::string>& warnings) {
    std::string text;
    text.reserve(bytes.size());
    bool dropped = false;
    for (size_t start = 0; start < bytes.size();) {
        size_t end = start;
        while (end < bytes.size() && bytes[end] != '\n' && bytes[end] != '\r')
            ++end;
        size_t first = start;
        while (first < end && (bytes[first] == ' ' || bytes[first] == '\t'))
            ++first;
        bool skinWeight = end - first >= 3 && bytes[first] == 'v' && bytes[first + 1] == 'w' &&
                          (bytes[first + 2] == ' ' || bytes[first + 2] == '\t');
        if (skinWeight)
            dropped = true;
        else
            text.append(reinterpret_cast<const char*>(bytes.data()) + start, end - start);
        if (end < bytes.size()) text += char(bytes[end]);
        start = end + 1;
    }
    if (dropped) warnings.push_back(name + ": vw (skin weight) lines are ignored");
    return text;
}

glm::dvec3 vec3At(const std::vector<tinyobj::real_t>& values, size_t i) {
    return glm::dvec3(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
}

} // namespace

Scene loadObj(const std::string& name, const std::vector<unsigned char>& bytes, const std::string& sceneDir,
              const std::string& root) {
    Scene scene;
    scene.path = name;
    ConfinedMaterials reader;
    reader.name = name;
    reader.sceneDir = sceneDir;
    reader.root = root;
    reader.warnings = &scene.warnings;

    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    std::istringstream text(withoutSkinWeights(name, bytes, scene.warnings));
    bool ok =
        tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &text, &reader, /*triangulate=*/true,
                         /*default_vcols_fallback=*/false);
    if (!reader.refused.empty()) throw Error(name + ": " + reader.refused);
    if (!ok || !err.empty()) {
        std::string first = err.substr(0, err.find('\n'));
        throw Error(name + ": " + (first.empty() ? "cannot be read as OBJ" : first));
    }

    const size_t vertexCount = attrib.vertices.size() / 3, normalCount = attrib.normals.size() / 3;
    for (size_t i = 0; i < attrib.vertices.size(); ++i)
        if (!std::isfinite(attrib.vertices[i])) fail(name, "v " + std::to_string(i / 3 + 1), "is not finite");
    for (size_t i = 0; i < attrib.normals.size(); ++i)
        if (!std::isfinite(attrib.normals[i])) fail(name, "vn " + std::to_string(i / 3 + 1), "is not finite");
    const bool colored = attrib.colors.size() == attrib.vertices.size();
    for (size_t i = 0; colored && i < attrib.colors.size(); ++i)
        if (!std::isfinite(attrib.colors[i]) || attrib.colors[i] < 0)
            fail(name, "v " + std::to_string(i / 3 + 1), "color is negative or not finite");

    for (const tinyobj::material_t& m : materials)
        scene.materials.push_back(material(name, m, scene.warnings));
    const uint32_t defaultIndex = uint32_t(scene.materials.size());
    scene.materials.push_back(defaultMaterial());

    // A corner with a normal shares the scene vertex of every corner with the same v and vn; one without
    // takes its face's normal, so it is its own vertex.
    std::unordered_map<uint64_t, uint32_t> sharedVertex;
    auto addVertex = [&](const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& c) {
        scene.positions.push_back(p);
        scene.normals.push_back(n);
        scene.colors.push_back(c);
        return uint32_t(scene.positions.size() - 1);
    };
    bool skippedLines = false;
    for (const tinyobj::shape_t& shape : shapes) {
        const std::string element = "group '" + shape.name + "'";
        skippedLines |= !shape.lines.indices.empty() || !shape.points.indices.empty();
        const tinyobj::mesh_t& mesh = shape.mesh;
        if (mesh.indices.size() != mesh.num_face_vertices.size() * 3)
            fail(name, element, "has a face tinyobjloader could not triangulate");
        if (mesh.indices.size() / 3 > kMaxSceneTriangles - scene.triangleCount())
            fail(name, element,
                 "brings the scene past " + std::to_string(kMaxSceneTriangles) +
                     " triangles, phonglab's limit");
        // One draw per run of faces with the same material, in the file's order.
        for (size_t f = 0; f < mesh.num_face_vertices.size();) {
            const int id = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
            const uint32_t materialIndex =
                id >= 0 && size_t(id) < materials.size() ? uint32_t(id) : defaultIndex;
            Draw draw;
            draw.material = materialIndex;
            draw.firstIndex = uint32_t(scene.indices.size());
            for (; f < mesh.num_face_vertices.size() &&
                   (f < mesh.material_ids.size() ? mesh.material_ids[f] : -1) == id;
                 ++f) {
                glm::dvec3 p[3], n[3], c[3];
                for (int k = 0; k < 3; ++k) {
                    const tinyobj::index_t& ix = mesh.indices[3 * f + size_t(k)];
                    if (ix.vertex_index < 0 || size_t(ix.vertex_index) >= vertexCount)
                        fail(name, element + " face " + std::to_string(f + 1),
                             "vertex index " + std::to_string(ix.vertex_index + 1) + " is out of range 1.." +
                                 std::to_string(vertexCount));
                    if (ix.normal_index < -1 ||
                        (ix.normal_index >= 0 && size_t(ix.normal_index) >= normalCount))
                        fail(name, element + " face " + std::to_string(f + 1),
                             "normal index " + std::to_string(ix.normal_index + 1) + " is out of range 1.." +
                                 std::to_string(normalCount));
                    p[k] = vec3At(attrib.vertices, size_t(ix.vertex_index));
                    n[k] = ix.normal_index >= 0 ? vec3At(attrib.normals, size_t(ix.normal_index))
                                                : glm::dvec3(0.0);
                    c[k] = colored ? vec3At(attrib.colors, size_t(ix.vertex_index)) : glm::dvec3(1.0);
                }
                glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
                double faceLen = glm::length(face);
                face = faceLen > 0 && std::isfinite(faceLen) ? face / faceLen : glm::dvec3(0.0, 0.0, 1.0);
                scene.faceNormals.push_back(face);
                for (int k = 0; k < 3; ++k) {
                    const tinyobj::index_t& ix = mesh.indices[3 * f + size_t(k)];
                    if (ix.normal_index < 0) { // as glTF does without NORMAL
                        scene.indices.push_back(addVertex(p[k], face, c[k]));
                        continue;
                    }
                    const uint64_t key =
                        uint64_t(uint32_t(ix.vertex_index)) << 32 | uint32_t(ix.normal_index);
                    auto [it, added] = sharedVertex.try_emplace(key, 0);
                    if (added) {
                        const double len = glm::length(n[k]);
                        it->second = addVertex(p[k], len > 1e-12 ? n[k] / len : glm::dvec3(0.0), c[k]);
                    }
                    scene.indices.push_back(it->second);
                }
            }
            draw.indexCount = uint32_t(scene.indices.size()) - draw.firstIndex;
            if (draw.indexCount > 0) scene.draws.push_back(draw);
        }
    }
    if (skippedLines) scene.warnings.push_back(name + ": lines and points are not drawn; they are skipped");
    if (!warn.empty()) {
        std::string first = warn.substr(0, warn.find('\n'));
        if (first.rfind("Material file", 0) != 0) scene.warnings.push_back(name + ": " + first);
    }
    return scene;
}

} // namespace pl
