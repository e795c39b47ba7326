#pragma once
// The one entry for scene files: glTF or OBJ by extension, then what the file did not say (a framing camera,
// the default lights) filled in the same way for both (docs/scenes.md).
#include "scene/scene.h"

#include <cstddef>
#include <string>

namespace pl {

// Throws pl::Error("FILE: element: problem") for anything the profile rejects.
Scene loadScene(const std::string& path, const LoadOptions& options = {});
// The same from bytes in memory (.gltf text or .glb); `name` stands for the file in errors, external files
// are resolved relative to baseDir and inside it (or inside options.assetRoot). For tests and the fuzzer.
Scene loadSceneFromMemory(const std::string& name, const unsigned char* data, size_t size,
                          const std::string& baseDir, const LoadOptions& options = {});

} // namespace pl
