#pragma once
// Wavefront OBJ with its MTL as a scene (docs/scenes.md, "OBJ and MTL"), through tinyobjloader.
#include "scene/scene.h"

#include <vector>

namespace pl {

// One mesh of the file's groups, each group and material a draw, in world space as written. `name` names the
// file in errors; the .mtl files it names are resolved inside `root` like a glTF's buffers. No camera and no
// lights: loadScene adds the framing camera and the default lights. Throws pl::Error("NAME: element:
// problem"). The bytes are released once their text is read, so a flood of vertices costs its floats and
// one copy of the text.
Scene loadObj(const std::string& name, std::vector<unsigned char> bytes, const std::string& sceneDir,
              const std::string& root);

// The most corners one OBJ face may have: tinyobjloader's ear clipping takes quadratic time (160,000 corners
// run for minutes), and real models stay far below (docs/security.md).
constexpr size_t kMaxObjFaceCorners = 4096;
// The most v, vn or vt lines an OBJ may hold: three per triangle of the scene's limit, more than any
// triangle could use.
constexpr size_t kMaxObjVertices = 3 * kMaxSceneTriangles;

} // namespace pl
