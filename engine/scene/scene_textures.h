#pragma once
// A scene's textures as its loader finds them, in two steps (docs/security.md, "Textures"): while the
// materials are read, each image and color space used becomes a scene texture whose header is read and
// charged to the scene's budget; once all are known, each distinct image (compared by contents: four image
// entries naming one file are one) is decoded once and each of its color spaces gets its mip chain, level 0
// shared. So a scene over the budget is refused before anything is decoded. The glTF and OBJ loaders share
// it.
#include "scene/scene.h"

#include <memory>
#include <unordered_map>
#include <vector>

namespace pl {

class SceneTextureMaker {
  public:
    explicit SceneTextureMaker(Scene& scene) : scene_(scene) {}

    // A new scene texture of the image `bytes` (which must outlive decodeAll) read as color (sRGB) or data,
    // with `sampler`; `name` stands for the image in errors ("FILE: images[2]"). Throws pl::Error for an
    // image whose header is refused or that takes the scene past kMaxSceneTextureTexels.
    int add(const std::vector<unsigned char>& bytes, const std::string& name, bool srgb,
            const Sampler& sampler);

    // Decodes every image added, once, and gives each scene texture its chain.
    void decodeAll();

  private:
    struct Chain {
        const std::vector<unsigned char>* bytes; // the first image with these contents
        bool srgb;
        std::string name;
        std::vector<size_t> users; // scene textures
    };
    Chain& chainFor(const std::vector<unsigned char>& bytes, const std::string& name, bool srgb);

    Scene& scene_;
    std::unordered_multimap<size_t, const std::vector<unsigned char>*> byContent_;
    std::vector<Chain> chains_;
    uint64_t texels_ = 0; // level 0 of every chain, against kMaxSceneTextureTexels
};

} // namespace pl
