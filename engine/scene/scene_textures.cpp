#include "scene/scene_textures.h"
#include "core/error.h"

#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <string_view>
#include <thread>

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

namespace {

// Runs job(0) ... job(count - 1) on the machine's cores; the first job (by index) that threw is rethrown, so
// that a scene with two broken images always names the same one.
void runParallel(size_t count, const std::function<void(size_t)>& job) {
    std::vector<std::exception_ptr> failed(count);
    std::atomic<size_t> next{0};
    auto worker = [&] {
        for (size_t i = next++; i < count; i = next++)
            try {
                job(i);
            } catch (...) {
                failed[i] = std::current_exception();
            }
    };
    const size_t threads = std::min<size_t>(count, std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t)
        pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool)
        t.join();
    for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);
}

} // namespace

void SceneTextureMaker::decodeAll() {
    // Each distinct image decoded once, then each chain built from it, both across the cores.
    std::vector<const std::vector<unsigned char>*> images;
    std::map<const std::vector<unsigned char>*, size_t> imageOf;
    for (const Chain& chain : chains_)
        if (imageOf.try_emplace(chain.bytes, images.size()).second) images.push_back(chain.bytes);
    std::vector<std::shared_ptr<const Rgba8Image>> decoded(images.size());
    std::vector<std::string> names(images.size());
    for (const Chain& chain : chains_)
        if (names[imageOf[chain.bytes]].empty()) names[imageOf[chain.bytes]] = chain.name;
    runParallel(images.size(), [&](size_t i) {
        decoded[i] = std::make_shared<const Rgba8Image>(decodeTexture(names[i], *images[i]));
    });
    std::vector<std::shared_ptr<const TextureLevels>> levels(chains_.size());
    runParallel(chains_.size(), [&](size_t c) {
        const Chain& chain = chains_[c];
        levels[c] = std::make_shared<const TextureLevels>(
            buildMipChain(decoded[imageOf.at(chain.bytes)], chain.srgb, chain.name));
    });
    for (size_t c = 0; c < chains_.size(); ++c)
        for (size_t user : chains_[c].users)
            scene_.textures[user].image = levels[c];
}

} // namespace pl
