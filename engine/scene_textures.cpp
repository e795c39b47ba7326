#include "scene_textures.h"
#include "error.h"

#include <map>
#include <string_view>

namespace pl {

int SceneTextureMaker::add(const std::vector<unsigned char>& bytes, const std::string& name, bool srgb,
                           const Sampler& sampler) {
    SceneTexture tex;
    tex.sampler = sampler;
    chainFor(bytes, name, srgb).users.push_back(scene_.textures.size());
    scene_.textures.push_back(tex);
    return int(scene_.textures.size() - 1);
}

SceneTextureMaker::Chain& SceneTextureMaker::chainFor(const std::vector<unsigned char>& bytes,
                                                      const std::string& name, bool srgb) {
    const size_t h = std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    const std::vector<unsigned char>* same = nullptr;
    auto [first, last] = byContent_.equal_range(h);
    for (auto it = first; it != last && !same; ++it)
        if (*it->second == bytes) same = it->second;
    if (!same) same = byContent_.emplace(h, &bytes)->second;
    for (Chain& chain : chains_)
        if (chain.bytes == same && chain.srgb == srgb) return chain;
    const TextureHeader header = readTextureHeader(name, bytes);
    texels_ += uint64_t(header.width) * header.height;
    if (texels_ > kMaxSceneTextureTexels)
        throw Error(name + ": the scene's textures would hold " + std::to_string(texels_) +
                    " texels, over phonglab's budget of " + std::to_string(kMaxSceneTextureTexels) + " (" +
                    std::to_string(kMaxSceneTextureTexels * 4 >> 20) + " MiB decoded)");
    chains_.push_back({same, srgb, name, {}});
    return chains_.back();
}

void SceneTextureMaker::decodeAll() {
    std::map<const std::vector<unsigned char>*, std::shared_ptr<const Rgba8Image>> decoded;
    for (Chain& chain : chains_) {
        std::shared_ptr<const Rgba8Image>& image = decoded[chain.bytes];
        if (!image) image = std::make_shared<const Rgba8Image>(decodeTexture(chain.name, *chain.bytes));
        auto levels = std::make_shared<const TextureLevels>(buildMipChain(image, chain.srgb, chain.name));
        for (size_t user : chain.users)
            scene_.textures[user].image = levels;
    }
}

} // namespace pl
