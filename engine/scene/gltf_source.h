#pragma once
// The bytes of a glTF file turned into tinygltf's model, with the checks tinygltf does not make on hostile
// input made first: the GLB container's sizes, the nesting depth of its JSON, and every external file it
// names resolved inside the allowed folder (docs/security.md).
#include <tiny_gltf.h>

#include <string>

namespace pl {

// The deepest JSON nesting a scene may have; real exporters write fewer than 10 levels.
constexpr int kMaxJsonDepth = 64;

struct GltfInput {
    std::string name;     // the file, as errors name it
    std::string sceneDir; // the folder relative references start from
    std::string root;     // the folder every external file must lie in (sceneDir, or a wider asset root)
};

// Throws pl::Error("NAME: element: problem").
tinygltf::Model parseGltf(const GltfInput& input, const unsigned char* data, size_t size);

// The deepest nesting of arrays and objects in JSON text, counted outside strings; stops counting at
// `limit` + 1 so that it never needs more than a counter.
int jsonDepth(const char* text, size_t size, int limit);

} // namespace pl
