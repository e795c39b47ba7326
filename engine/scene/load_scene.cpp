#include "scene/load_scene.h"
#include "core/error.h"
#include "core/untrusted_file.h"
#include "scene/gltf_scene.h"
#include "scene/obj_scene.h"
#include "scene/scene_defaults.h"

#include <algorithm>
#include <filesystem>

namespace pl {
namespace {

std::string extensionOf(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& ch : ext)
        ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return ext;
}

// What the file did not say: the framing camera and, for a lit scene without lights, the default rig.
void completeScene(Scene& scene, const LoadOptions& options) {
    if (std::all_of(scene.colors.begin(), scene.colors.end(),
                    [](const glm::dvec3& c) { return c == glm::dvec3(1.0); }))
        std::vector<glm::dvec3>().swap(scene.colors); // Scene::color gives the white
    if (!scene.texCoords.empty()) scene.texCoords.resize(scene.positions.size()); // draws without textures
    if (!scene.tangents.empty()) scene.tangents.resize(scene.positions.size());
    if (!scene.hasCamera) scene.camera = framingCamera(scene);
    if (options.toggleSpots)
        for (Light& l : scene.lights)
            toggleSpot(l);
    if (scene.lights.empty() && options.defaultLights && drawsLitMaterials(scene)) {
        scene.lights = defaultLights(scene, scene.camera);
        scene.defaultLights = true;
        scene.warnings.push_back(scene.path + ": the file has no lights; phonglab's default key and fill "
                                              "lights are used (--no-default-lights turns them off)");
    }
}

} // namespace

Scene loadScene(const std::string& path, const LoadOptions& options) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, not a scene file");
    const std::string ext = extensionOf(path);
    if (ext != ".gltf" && ext != ".glb" && ext != ".obj")
        throw Error(path + ": '" + ext + "' files are not read; phonglab reads .gltf, .glb and .obj scenes");
    std::vector<unsigned char> bytes = readUntrustedFile(path);
    std::string sceneDir = confinementRoot(std::filesystem::path(path).parent_path().string());
    if (ext != ".obj") return loadSceneFromMemory(path, bytes.data(), bytes.size(), sceneDir, options);
    if (options.cameraIndex > 0)
        throw Error(path + ": --camera " + std::to_string(options.cameraIndex) + ": an OBJ has no cameras");
    Scene scene = loadObj(path, std::move(bytes), sceneDir,
                          options.assetRoot.empty() ? sceneDir : confinementRoot(options.assetRoot));
    completeScene(scene, options);
    return scene;
}

Scene loadSceneFromMemory(const std::string& name, const unsigned char* data, size_t size,
                          const std::string& baseDir, const LoadOptions& options) {
    Scene scene = readGltf(name, data, size, baseDir, options);
    completeScene(scene, options);
    return scene;
}

} // namespace pl
