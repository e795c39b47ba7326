#pragma once
// A glTF 2.0 file (.gltf text or .glb) read into a Scene with the profile of docs/scenes.md: nodes flattened
// to world space, materials, lights and cameras translated. What the file does not say (camera, lights) is
// left to load_scene.h.
#include "scene/scene.h"

#include <cstddef>
#include <string>

namespace pl {

// `name` stands for the file in errors; external files are resolved relative to baseDir and inside it (or
// inside options.assetRoot). Throws pl::Error("FILE: element: problem").
Scene readGltf(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
               const LoadOptions& options);

} // namespace pl
