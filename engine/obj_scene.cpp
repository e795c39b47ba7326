#include "obj_scene.h"
#include "error.h"
#include "untrusted_file.h"

#include <tiny_obj_loader.h>

#include <cctype>
#include <cmath>
#include <map>
#include <sstream>
#include <streambuf>
#include <string_view>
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

// A read-only stream over text that is already in memory, so that tinyobjloader reads it without a copy.
struct TextStream : std::streambuf {
    explicit TextStream(std::string& text) { setg(text.data(), text.data(), text.data() + text.size()); }
};

bool isBlank(unsigned char c) {
    return c == ' ' || c == '\t';
}

// The statement a line starts with (`v`, `vn`, `f`, ...), after leading blanks.
std::string_view keywordOf(const unsigned char* first, const unsigned char* end) {
    const unsigned char* k = first;
    while (k < end && !isBlank(*k))
        ++k;
    return std::string_view(reinterpret_cast<const char*>(first), size_t(k - first));
}

// What one pass over the lines finds before tinyobjloader sees them: how many vertices each kind has, so that
// no face, count or index is one that tinyobjloader cannot take safely.
struct ObjScan {
    std::string name;
    size_t line = 0;
    size_t positions = 0, normals = 0, texCoords = 0;
    size_t triangles = 0; // after triangulation: a face of n corners makes n - 2

    [[noreturn]] void refuse(const std::string& problem) const {
        throw Error(name + ": line " + std::to_string(line) + ": " + problem);
    }
    void countVertex(size_t& count, const char* keyword) {
        if (++count > kMaxObjVertices)
            refuse("more than " + std::to_string(kMaxObjVertices) + " " + keyword +
                   " lines, phonglab's limit (three per triangle of its " +
                   std::to_string(kMaxSceneTriangles) + ")");
    }
    // tinyobjloader reads indices with atoi, undefined past INT_MAX: such an index is refused with its
    // digits as written, the range it had to be in beside them.
    void checkIndex(std::string_view part, const char* what, size_t count) const {
        size_t sign = !part.empty() && (part[0] == '-' || part[0] == '+') ? 1 : 0, end = sign;
        while (end < part.size() && std::isdigit(static_cast<unsigned char>(part[end])))
            ++end;
        std::string_view magnitude = part.substr(sign, end - sign);
        while (magnitude.size() > 1 && magnitude[0] == '0')
            magnitude.remove_prefix(1);
        if (magnitude.size() > 10 || (magnitude.size() == 10 && magnitude > "2147483647"))
            refuse(std::string(what) + " index " + std::string(part.substr(0, end)) + " is out of range 1.." +
                   std::to_string(count));
    }
    // An f, l or p statement: its corners counted and each index checked.
    void checkElement(const unsigned char* at, const unsigned char* end, bool face) {
        size_t corners = 0;
        while (at < end) {
            while (at < end && isBlank(*at))
                ++at;
            const unsigned char* token = at;
            while (at < end && !isBlank(*at))
                ++at;
            if (token == at) break;
            ++corners;
            std::string_view t(reinterpret_cast<const char*>(token), size_t(at - token));
            static const char* const what[3] = {"vertex", "texture coordinate", "normal"};
            const size_t counts[3] = {positions, texCoords, normals};
            for (int part = 0; part < 3 && !t.empty(); ++part) {
                const size_t slash = t.find('/');
                checkIndex(t.substr(0, slash), what[part], counts[part]);
                t = slash == std::string_view::npos ? std::string_view() : t.substr(slash + 1);
            }
        }
        if (!face) return;
        if (corners > kMaxObjFaceCorners)
            refuse("a face of " + std::to_string(corners) + " corners is over phonglab's limit of " +
                   std::to_string(kMaxObjFaceCorners));
        // tinyobjloader keeps every corner before phonglab sees one: a flood of faces is refused here.
        triangles += corners > 2 ? corners - 2 : 0;
        if (triangles > kMaxSceneTriangles)
            refuse("brings the scene past " + std::to_string(kMaxSceneTriangles) +
                   " triangles, phonglab's limit");
    }
};

// The text tinyobjloader reads: the file without its `vw` (skin weight) lines, which phonglab does not use
// and which tinyobjloader casts to int without a range check (undefined behaviour for 2.4e24, the OBJ
// fuzzer's find), and without `t` (tag) lines, each of which may make it allocate 24,576 values. Lines end
// at \n or \r, as tinyobjloader ends them (the fuzzer's second find); the separators are kept as they were.
std::string readableText(const std::string& name, const std::vector<unsigned char>& bytes,
                         std::vector<std::string>& warnings) {
    std::string text;
    text.reserve(bytes.size());
    bool droppedWeights = false, droppedTags = false;
    ObjScan scan{name};
    for (size_t start = 0; start < bytes.size();) {
        size_t end = start;
        while (end < bytes.size() && bytes[end] != '\n' && bytes[end] != '\r')
            ++end;
        ++scan.line;
        size_t first = start;
        while (first < end && isBlank(bytes[first]))
            ++first;
        const unsigned char* lineEnd = bytes.data() + end;
        const std::string_view keyword = keywordOf(bytes.data() + first, lineEnd);
        const unsigned char* rest = bytes.data() + first + keyword.size();
        bool keep = true;
        if (keyword == "vw")
            keep = false, droppedWeights = true;
        else if (keyword == "t")
            keep = false, droppedTags = true;
        else if (keyword == "v")
            scan.countVertex(scan.positions, "v");
        else if (keyword == "vn")
            scan.countVertex(scan.normals, "vn");
        else if (keyword == "vt")
            scan.countVertex(scan.texCoords, "vt");
        else if (keyword == "f" || keyword == "l" || keyword == "p")
            scan.checkElement(rest, lineEnd, keyword == "f");
        if (keep) text.append(reinterpret_cast<const char*>(bytes.data()) + start, end - start);
        if (end < bytes.size()) text += char(bytes[end]);
        // tinyobjloader ends a line at \r\n as one: so does the count of lines.
        if (end + 1 < bytes.size() && bytes[end] == '\r' && bytes[end + 1] == '\n') text += '\n', ++end;
        start = end + 1;
    }
    if (droppedWeights) warnings.push_back(name + ": vw (skin weight) lines are ignored");
    if (droppedTags) warnings.push_back(name + ": t (tag) lines are ignored");
    return text;
}

glm::dvec3 vec3At(const std::vector<tinyobj::real_t>& values, size_t i) {
    return glm::dvec3(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
}

} // namespace

Scene loadObj(const std::string& name, std::vector<unsigned char> bytes, const std::string& sceneDir,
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
    std::string text = readableText(name, bytes, scene.warnings);
    std::vector<unsigned char>().swap(bytes);
    TextStream buffer(text);
    std::istream stream(&buffer);
    bool ok =
        tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream, &reader, /*triangulate=*/true,
                         /*default_vcols_fallback=*/false);
    std::string().swap(text);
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
