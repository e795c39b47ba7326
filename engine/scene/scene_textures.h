#pragma once
// A scene's textures as its loader finds them, in two steps (docs/security.md, "Textures"): while the
// materials are read, each image and color space used becomes a scene texture whose header is read and
// charged to the scene's budget; once all are known, each distinct image (compared by contents: four image
// entries naming one file are one) is decoded once and each of its color spaces gets its mip chain, level 0
// shared. So a scene over the budget is refused before anything is decoded. The glTF and OBJ loaders share
// it.
#include "scene/scene.h"

#include <functional>
#include <memory>
#include <set>
#include <unordered_map>
#include <vector>

namespace pl {

class SceneTextureMaker {
  public:
    explicit SceneTextureMaker(Scene& scene) : scene_(scene) {}

    // The scene texture of the image `bytes` (which must outlive decodeAll) read as color (sRGB) or data,
    // with `sampler`: the one made before for the same contents, color space and sampler, else a new one;
    // -1 when that would be past kMaxSceneTextures. `name` stands for the image in errors ("FILE:
    // images[2]"). Throws pl::Error for an image whose header is refused or that takes the scene past
    // kMaxSceneTextureTexels.
    int add(const std::vector<unsigned char>& bytes, const std::string& name, bool srgb,
            const Sampler& sampler);

    // What a texture made on the host computes from its sources, decoded (derived_textures.h). It may leave
    // a note for the scene's warnings (what it found the image to be).
    // A recipe may hand back a source as it is (a "bump" map that is a normal map already): no copy is made.
    using Decoded = std::shared_ptr<const Rgba8Image>;
    using Recipe = std::function<Decoded(const std::vector<Decoded>& sources, std::string& note)>;

    // The scene texture (shared, or -1, as add's) that `recipe` makes from the images `sources` (each of
    // which must outlive decodeAll), read as color or data; `recipeKey` names what the recipe computes with
    // its parameters, so that two textures of the same sources and key are one. It is charged to the budget
    // at its largest source's size, which is what the recipes make, and each source's decode as every
    // image's is.
    int addDerived(const std::vector<const std::vector<unsigned char>*>& sources, const std::string& name,
                   bool srgb, const Sampler& sampler, const std::string& recipeKey, Recipe recipe);

    // Decodes every image added, once, and gives each scene texture its chain.
    void decodeAll();

  private:
    struct Chain {
        std::vector<const std::vector<unsigned char>*> sources; // each the first image with its contents
        bool srgb;
        std::string name;
        std::vector<size_t> users; // scene textures
        std::string recipeKey;     // empty: the chain is its one source's image
        Recipe recipe;
    };
    const std::vector<unsigned char>* firstWithContents(const std::vector<unsigned char>& bytes);

    Scene& scene_;
    std::unordered_multimap<size_t, const std::vector<unsigned char>*> byContent_;
    std::vector<Chain> chains_;
    uint64_t texels_ = 0; // every decode and level 0 (addDerived), against kMaxSceneTextureTexels
    std::set<const std::vector<unsigned char>*> chargedSources_, plainSources_; // decoded; made a plain chain
};

} // namespace pl
