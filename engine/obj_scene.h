#pragma once
// Wavefront OBJ with its MTL as a scene (docs/scenes.md, "OBJ and MTL"), through tinyobjloader.
#include "scene.h"

#include <vector>

namespace pl {

// One mesh of the file's groups, each group and material a draw, in world space as written. `name` names the
// file in errors; the .mtl files it names are resolved inside `root` like a glTF's buffers. No camera and no
// lights: loadScene adds the framing camera and the default lights. Throws pl::Error("NAME: element:
// problem").
Scene loadObj(const std::string& name, const std::vector<unsigned char>& bytes, const std::string& sceneDir,
              const std::string& root);

} // namespace pl
