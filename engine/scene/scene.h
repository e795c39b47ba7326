#pragma once
// The scene as phonglab sees it after loading a glTF file: flattened to world space in double precision,
// validated against the profile of docs/scenes.md, ready for both the GPU renderer and the CPU reference.
#include "scene/texture.h"

#include "../../shaders/shared_types.h"

#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace pl {

enum class LightType { Point, Spot, Directional };
enum class AlphaMode { Opaque, Mask, Blend };

// The most distinct textures a scene uploads; more are dropped with a warning. The shaders bind each
// material's own textures (set 1), so nothing there is sized by it: it caps how many images one file can make
// phonglab decode and keep, beside the texture budget in bytes (docs/security.md).
constexpr size_t kMaxSceneTextures = 32;

struct Material {
    std::string name;
    glm::dvec3 emissive{0.0}, ambient{0.0}, diffuse{0.8}, specular{0.5};
    double shininess = 30.0;
    bool unlit = false;
    bool doubleSided = false;
    // Textures (Scene::textures, -1: none), sampled at the draw's texture coordinates (Scene::texCoords):
    // baseColorTexture, emissiveTexture, ... as shared_types.h lists them, with what each multiplies.
#define PL_MATERIAL_TEXTURE_FIELD(NAME, BINDING, EFFECT, INFO, UNLIT) int NAME##Texture = -1;
    PL_MATERIAL_TEXTURES(PL_MATERIAL_TEXTURE_FIELD)
#undef PL_MATERIAL_TEXTURE_FIELD
    double occlusionStrength = 1.0, normalScale = 1.0;
    double alpha = 1.0; // baseColorFactor.a, times the base color texel's alpha
    AlphaMode alphaMode = AlphaMode::Opaque;
    double alphaCutoff = 0.5; // AlphaMode::Mask: discarded below
};

struct Light {
    std::string name;
    LightType type = LightType::Point;
    glm::dvec3 position{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};  // unit; spot and directional
    glm::dvec3 intensity{1.0};             // color * intensity
    glm::dvec3 attenuation{0.0, 0.0, 1.0}; // kc, kl, kq
    double range = 0.0;                    // 0: no range window
    double innerCone = 0.0, outerCone = 0.7853981633974483;
};

struct Camera {
    bool orthographic = false;
    glm::dvec3 position{0.0};
    glm::dmat3 rotation{1.0}; // columns: right, up, back (the camera looks down -Z)
    double yfov = 1.0471975511965976;
    double znear = 0.01;
    double zfar = 200.0; // +inf for an infinite perspective
    double xmag = 1.0, ymag = 1.0;
};

// One glTF primitive after flattening: its triangles are corners [firstIndex, firstIndex + indexCount) of
// Scene::indices, triangles firstIndex / 3 onwards.
struct Draw {
    uint32_t material = 0;
    uint32_t firstIndex = 0;
    uint32_t indexCount = 0;
};

struct AnalyticSphere {
    glm::dvec3 center{0.0};
    double radius = 1.0;
    uint32_t draw = 0; // the draw whose mesh approximates it
};

// Triangles are indexed: corners 3t, 3t+1, 3t+2 of `indices` name triangle t's vertices, and corner 3t is its
// provoking vertex. Vertices are shared where the file shares them (an indexed mesh with normals), so that a
// big mesh costs its vertices once (docs/architecture.md, "Memory"); every vertex is some triangle's corner.
struct Scene {
    std::string path;
    std::vector<Material> materials;
    std::vector<Light> lights;
    std::vector<Draw> draws;
    std::vector<AnalyticSphere> spheres;
    Camera camera;
    bool hasCamera = false;     // the file's own camera; otherwise the framing camera (scene_defaults.h)
    bool defaultLights = false; // the file has no lights and phonglab's default rig was added
    glm::dvec3 ambient{0.25};
    std::vector<glm::dvec3> positions; // per vertex, world space
    std::vector<glm::dvec3> normals;   // per vertex: unit world normals, or zero where the file's was zero
    // COLOR_0 rgb, 1 where absent; empty where every vertex is white (most files: 72 MB for 1M triangles).
    std::vector<glm::dvec3> colors;
    std::vector<glm::dvec2> texCoords; // empty, or one per vertex: the set its material's textures use
    // Empty, or one per vertex: the file's TANGENT in world space (xyz unit, w the bitangent's sign), zero
    // where a vertex has none (its normal map then derives the frame per fragment).
    std::vector<glm::dvec4> tangents;
    std::vector<SceneTexture> textures;
    std::vector<uint32_t> indices; // per corner: three per triangle, into the per-vertex arrays
    std::vector<glm::dvec3>
        faceNormals; // one per triangle, unit, from the winding (front = counter-clockwise)
    std::vector<std::string> warnings;

    size_t triangleCount() const { return indices.size() / 3; }
    glm::dvec3 color(size_t vertex) const { return colors.empty() ? glm::dvec3(1.0) : colors[vertex]; }
};

struct LoadOptions {
    int cameraIndex = -1;      // -1: the first camera node of the default scene
    std::string assetRoot;     // the folder external files must lie in; empty: the scene's own folder
    bool defaultLights = true; // add the default key and fill lights to a lit scene whose file has none
    bool toggleSpots = false;  // start each of the file's lights as the viewer's F makes it (toggleSpot)
};

// The most triangles a scene may hold after instancing (docs/security.md).
constexpr size_t kMaxSceneTriangles = size_t(1) << 23;

// The largest texture coordinate, and texture-transform offset or scale, a scene may hold (docs/security.md):
// far past it float32 no longer resolves the texels the GPU and the reference sample alike, and past about
// 1e18 no integer holds a texel index. Real files tile a few hundred times at most.
constexpr double kMaxTexCoord = 65536.0;
// Empty when |value| <= kMaxTexCoord; else "VALUE is outside [-65536, 65536], phonglab's range for texture
// coordinates" (VALUE in the fewest digits that read back as it), for the loaders to put after the element
// they name.
std::string texCoordRangeProblem(double value);

// The scene with every analytic sphere's mesh replaced by a UV sphere of `segments` around and segments / 2
// rings (smooth normals), for measuring what tessellation costs and how much error it leaves.
Scene withTessellatedSpheres(const Scene& scene, uint32_t segments);

// Frees what a renderer holds on the device once it does: the vertex arrays (positions, normals, colors,
// texture coordinates, tangents, indices, face normals) and the textures' texels (their names and samplers
// stay). Its frames need only the draws, materials, lights, camera and texture samplers; on a 1M-triangle
// mesh the arrays are about 60 MB, an 8192x8192 texture's levels 341 MiB (docs/architecture.md, "Memory").
// The scene can then be neither uploaded again nor rendered by the reference.
void releaseUploaded(Scene& scene);
// One image's texels, once the device holds them (RendererOptions::textureUploaded): every scene texture of
// those levels lets go of them, and the memory goes back to the system.
void releaseTexture(Scene& scene, const TextureLevels& uploaded);

// F in the viewer, and the lab's two states: a point light becomes a spot with the cone it carries (the glTF
// default, or extras.phong.spot), and a spot becomes a point light that keeps its cone for the next toggle.
// Directional lights stay as they are.
void toggleSpot(Light& light);

// The lab's camera: scenes/lab08.gltf carries it, and a scene without triangles gets it.
Camera labCamera();

// glTF's default material as the profile reads it (docs/scenes.md): white Kd and Ka.
Material defaultMaterial();

} // namespace pl
