// The scene's own operations, whichever file it came from: the defaults every loader starts from, the
// analytic spheres tessellated, the spot toggle, and what a renderer frees once it holds the scene.
#include "scene/scene.h"

#include <malloc.h>
#include "core/constants.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace pl {

std::string texCoordRangeProblem(double value) {
    if (std::abs(value) <= kMaxTexCoord) return {};
    char text[40];
    std::snprintf(text, sizeof text, "%.15g", value);
    if (std::strtod(text, nullptr) != value) std::snprintf(text, sizeof text, "%.17g", value);
    return std::string(text) + " is outside [-65536, 65536], phonglab's range for texture coordinates";
}

Material defaultMaterial() {
    Material m;
    m.name = "(default)";
    m.diffuse = glm::dvec3(1.0); // glTF's default baseColorFactor
    m.ambient = m.diffuse;
    return m;
}

void releaseTexture(Scene& scene, const TextureLevels& uploaded) {
    for (SceneTexture& t : scene.textures)
        if (t.image.get() == &uploaded) t.image.reset();
    malloc_trim(0); // see releaseUploaded
}

void releaseUploaded(Scene& scene) {
    for (SceneTexture& t : scene.textures)
        t.image.reset();
    // Swapped with empty ones: `v = {}` assigns an empty list and keeps the capacity.
    std::vector<glm::dvec3>().swap(scene.positions);
    std::vector<glm::dvec3>().swap(scene.normals);
    std::vector<glm::dvec3>().swap(scene.colors);
    std::vector<glm::dvec2>().swap(scene.texCoords);
    std::vector<glm::dvec4>().swap(scene.tangents);
    std::vector<uint32_t>().swap(scene.indices);
    std::vector<glm::dvec3>().swap(scene.faceNormals);
    // The allocator keeps what the loader's threads freed in their arenas; hand it back to the system, or
    // the frame's own memory comes on top of it (DamagedHelmet: 40 MiB of its peak).
    malloc_trim(0);
}

Scene withTessellatedSpheres(const Scene& scene, uint32_t segments) {
    Scene out = scene;
    out.positions.clear();
    out.normals.clear();
    out.colors.clear();
    out.indices.clear();
    out.texCoords.clear();
    out.tangents.clear();
    out.faceNormals.clear();
    out.draws.clear();
    const uint32_t rings = std::max(2u, segments / 2);
    for (uint32_t d = 0; d < scene.draws.size(); ++d) {
        const Draw& in = scene.draws[d];
        Draw draw = in;
        draw.firstIndex = uint32_t(out.indices.size());
        const AnalyticSphere* sphere = nullptr;
        for (const AnalyticSphere& s : scene.spheres)
            if (s.draw == d) sphere = &s;
        // One vertex per corner; the texture coordinates and tangents of the scene's vertex `from`, or zero
        // for a sphere's new vertex, where the scene has them.
        auto emit = [&](const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& color, int64_t from) {
            out.indices.push_back(uint32_t(out.positions.size()));
            out.positions.push_back(p);
            out.normals.push_back(n);
            if (!scene.colors.empty()) out.colors.push_back(color); // empty: all white (Scene::color)
            if (!scene.texCoords.empty())
                out.texCoords.push_back(from >= 0 ? scene.texCoords[size_t(from)] : glm::dvec2(0.0));
            if (!scene.tangents.empty())
                out.tangents.push_back(from >= 0 ? scene.tangents[size_t(from)] : glm::dvec4(0.0));
        };
        if (!sphere) {
            for (uint32_t c = in.firstIndex; c < in.firstIndex + in.indexCount; ++c) {
                const uint32_t v = scene.indices[c];
                emit(scene.positions[v], scene.normals[v], scene.color(v), v);
            }
            for (uint32_t t = in.firstIndex / 3; t < (in.firstIndex + in.indexCount) / 3; ++t)
                out.faceNormals.push_back(scene.faceNormals[t]);
        } else {
            auto unit = [&](uint32_t ring, uint32_t seg) {
                double th = kPi * ring / rings, ph = 2 * kPi * seg / segments;
                return glm::dvec3(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
            };
            for (uint32_t ring = 0; ring < rings; ++ring)
                for (uint32_t seg = 0; seg < segments; ++seg) {
                    glm::dvec3 a = unit(ring, seg), b = unit(ring + 1, seg), c = unit(ring, seg + 1),
                               e = unit(ring + 1, seg + 1);
                    for (auto tri :
                         {std::array<glm::dvec3, 3>{a, b, c}, std::array<glm::dvec3, 3>{c, b, e}}) {
                        glm::dvec3 face = glm::cross(tri[1] - tri[0], tri[2] - tri[0]);
                        if (glm::length(face) < 1e-15) continue; // the poles' degenerate halves
                        for (const glm::dvec3& n : tri)
                            emit(sphere->center + sphere->radius * n, n, glm::dvec3(1.0), -1);
                        out.faceNormals.push_back(glm::normalize(face));
                    }
                }
        }
        draw.indexCount = uint32_t(out.indices.size()) - draw.firstIndex;
        out.draws.push_back(draw);
    }
    return out;
}

void toggleSpot(Light& light) {
    if (light.type == LightType::Point)
        light.type = LightType::Spot;
    else if (light.type == LightType::Spot)
        light.type = LightType::Point;
}

Camera labCamera() {
    Camera cam;
    cam.position = glm::dvec3(0.0, 1.6, 2.5);
    double pitch = -15.0 * kPi / 180.0;
    cam.rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), pitch, glm::dvec3(1.0, 0.0, 0.0)));
    cam.yfov = 60.0 * kPi / 180.0;
    cam.znear = 0.01;
    cam.zfar = 200.0;
    return cam;
}
} // namespace pl
