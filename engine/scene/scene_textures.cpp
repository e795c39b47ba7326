#include "scene/scene_textures.h"
#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <string_view>
#include <thread>

namespace pl {

const std::vector<unsigned char>*
SceneTextureMaker::firstWithContents(const std::vector<unsigned char>& bytes) {
    const size_t h = std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    auto [first, last] = byContent_.equal_range(h);
    for (auto it = first; it != last; ++it)
        if (*it->second == bytes) return it->second;
    return byContent_.emplace(h, &bytes)->second;
}

namespace {

bool sameSampler(const Sampler& a, const Sampler& b) {
    return a.magLinear == b.magLinear && a.minLinear == b.minLinear && a.mipmaps == b.mipmaps &&
           a.mipLinear == b.mipLinear && a.wrapS == b.wrapS && a.wrapT == b.wrapT &&
           a.anisotropy == b.anisotropy;
}

} // namespace

int SceneTextureMaker::add(const std::vector<unsigned char>& bytes, const std::string& name, bool srgb,
                           const Sampler& sampler) {
    return addDerived({&bytes}, name, srgb, sampler, "", nullptr);
}

int SceneTextureMaker::addDerived(const std::vector<const std::vector<unsigned char>*>& sources,
                                  const std::string& name, bool srgb, const Sampler& sampler,
                                  const std::string& recipeKey, Recipe recipe) {
    Chain chain{{}, srgb, name, {}, recipeKey, std::move(recipe)};
    for (const std::vector<unsigned char>* bytes : sources)
        chain.sources.push_back(firstWithContents(*bytes));
    Chain* same = nullptr;
    for (Chain& c : chains_)
        if (c.sources == chain.sources && c.srgb == srgb && c.recipeKey == recipeKey) same = &c;
    // The same image (and derivation) with the same sampler is the same scene texture, however many
    // materials name it: one slot of the scene's kMaxSceneTextures.
    if (same)
        for (size_t user : same->users)
            if (sameSampler(scene_.textures[user].sampler, sampler)) return int(user);
    if (scene_.textures.size() >= kMaxSceneTextures) return -1;
    if (!same) { // only a new chain has its headers read and is charged to the budget
        // Every decoded source once, at its real size (a 16-bit PNG's decode holds its 16-bit channels, 8
        // bytes a pixel, beside the 8-bit result: three texels' worth); a plain chain's level 0 is its
        // source's decode, a second color space of it another level 0; a derived chain's level 0 is its own,
        // at its largest source's size.
        uint64_t largest = 0;
        for (size_t i = 0; i < sources.size(); ++i) {
            const TextureHeader header = readTextureHeader(name, *sources[i]);
            const uint64_t pixels = uint64_t(header.width) * header.height;
            largest = std::max(largest, pixels);
            if (chargedSources_.insert(chain.sources[i]).second)
                texels_ += pixels * (header.sixteenBit ? 3 : 1);
        }
        if (chain.recipe || !plainSources_.insert(chain.sources[0]).second) texels_ += largest;
        if (texels_ > kMaxSceneTextureTexels)
            throw Error(name + ": the scene's textures would hold " + std::to_string(texels_) +
                        " texels, over phonglab's budget of " + std::to_string(kMaxSceneTextureTexels) +
                        " (" + std::to_string(kMaxSceneTextureTexels * 4 >> 20) + " MiB decoded)");
        chains_.push_back(std::move(chain));
        same = &chains_.back();
    }
    same->users.push_back(scene_.textures.size());
    SceneTexture tex;
    tex.sampler = sampler;
    scene_.textures.push_back(tex);
    return int(scene_.textures.size() - 1);
}

void SceneTextureMaker::decodeAll() {
    // Each distinct image decoded once, then each chain made from its images, both across the cores.
    std::vector<const std::vector<unsigned char>*> images;
    std::vector<std::string> names;
    std::map<const std::vector<unsigned char>*, size_t> imageOf;
    for (const Chain& chain : chains_)
        for (const std::vector<unsigned char>* source : chain.sources)
            if (imageOf.try_emplace(source, images.size()).second) {
                images.push_back(source);
                names.push_back(chain.name);
            }
    std::vector<std::shared_ptr<const Rgba8Image>> decoded(images.size());
    runParallel(images.size(), [&](size_t i) {
        decoded[i] = std::make_shared<const Rgba8Image>(decodeTexture(names[i], *images[i]));
    });
    std::vector<std::shared_ptr<const TextureLevels>> levels(chains_.size());
    std::vector<std::string> notes(chains_.size());
    runParallel(chains_.size(), [&](size_t c) {
        const Chain& chain = chains_[c];
        std::shared_ptr<const Rgba8Image> base = decoded[imageOf.at(chain.sources[0])];
        if (chain.recipe) {
            std::vector<std::shared_ptr<const Rgba8Image>> inputs;
            for (const std::vector<unsigned char>* source : chain.sources)
                inputs.push_back(decoded[imageOf.at(source)]);
            base = chain.recipe(inputs, notes[c]);
        }
        levels[c] = std::make_shared<const TextureLevels>(buildMipChain(base, chain.srgb, chain.name));
    });
    for (size_t c = 0; c < chains_.size(); ++c) {
        if (!notes[c].empty()) scene_.warnings.push_back(chains_[c].name + ": " + notes[c]);
        for (size_t user : chains_[c].users)
            scene_.textures[user].image = levels[c];
    }
}

} // namespace pl
