#include "gpu_textures.h"
#include "error.h"

#include <algorithm>
#include <cstring>
#include <map>

namespace pl {
namespace {

VkSamplerAddressMode addressMode(Wrap w) {
    return w == Wrap::ClampToEdge      ? VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE
           : w == Wrap::MirroredRepeat ? VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT
                                       : VK_SAMPLER_ADDRESS_MODE_REPEAT;
}

VkSampler createSampler(Context& ctx, const Sampler& s, uint32_t levels) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = s.magLinear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    info.minFilter = s.minLinear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    info.mipmapMode = s.mipLinear ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
    info.addressModeU = addressMode(s.wrapS);
    info.addressModeV = addressMode(s.wrapT);
    info.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    info.minLod = 0.0f;
    // Without mipmaps, glTF's NEAREST and LINEAR min filters read level 0 alone (docs/scenes.md).
    info.maxLod = s.mipmaps ? float(levels - 1) : 0.0f;
    if (s.anisotropy > 1.0f && ctx.samplerAnisotropy) {
        info.anisotropyEnable = VK_TRUE;
        info.maxAnisotropy = std::min(s.anisotropy, ctx.properties.limits.maxSamplerAnisotropy);
    }
    VkSampler sampler;
    PL_VK(vkCreateSampler(ctx.device, &info, nullptr, &sampler));
    return sampler;
}

// An image with room for every level, and where each level's bytes go in the one staging buffer of the
// upload.
struct PendingImage {
    Texture texture;
    std::vector<VkBufferImageCopy> copies;
};

PendingImage createLevels(Context& ctx, const TextureLevels& t, std::vector<uint8_t>& staging) {
    const VkFormat format = t.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
    const Rgba8Image& base = t.levels.front();
    PendingImage p;
    p.texture = createTexture(ctx, base.width, base.height, format,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                              VK_IMAGE_ASPECT_COLOR_BIT, VK_SAMPLE_COUNT_1_BIT, uint32_t(t.levels.size()));
    for (uint32_t i = 0; i < t.levels.size(); ++i) {
        const Rgba8Image& l = t.levels[i];
        VkBufferImageCopy c{};
        c.bufferOffset = staging.size();
        c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, i, 0, 1};
        c.imageExtent = {l.width, l.height, 1};
        p.copies.push_back(c);
        staging.insert(staging.end(), l.rgba.begin(), l.rgba.end()); // 4-byte texels keep offsets aligned
    }
    return p;
}

// Every image's levels through one staging buffer and one submission, then to shader-read layout.
void uploadAll(Context& ctx, const std::vector<PendingImage>& images, const std::vector<uint8_t>& bytes) {
    Buffer staging = createHostBuffer(ctx, bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    try {
        std::memcpy(staging.mapped, bytes.data(), bytes.size());
        submitOnce(ctx, [&](VkCommandBuffer cmd) {
            for (const PendingImage& p : images) {
                const Texture& tex = p.texture;
                imageBarrier(cmd, tex.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                             VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, 0,
                             VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, tex.mipLevels);
                vkCmdCopyBufferToImage(cmd, staging.buffer, tex.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                       uint32_t(p.copies.size()), p.copies.data());
                imageBarrier(cmd, tex.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                             VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                             VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, tex.mipLevels);
            }
        });
    } catch (...) {
        destroyBuffer(ctx, staging);
        throw;
    }
    destroyBuffer(ctx, staging);
}

} // namespace

GpuTextures uploadTextures(Context& ctx, const Scene& scene) {
    GpuTextures g;
    std::vector<PendingImage> pending;
    try {
        std::vector<uint8_t> bytes;
        TextureLevels white;
        white.levels.push_back({1, 1, {255, 255, 255, 255}});
        pending.push_back(createLevels(ctx, white, bytes));
        g.white = pending.back().texture;
        g.whiteSampler = createSampler(ctx, Sampler{}, 1);
        std::map<const TextureLevels*, uint32_t> uploaded;
        for (const SceneTexture& t : scene.textures) {
            auto [it, added] = uploaded.try_emplace(t.image.get(), uint32_t(g.images.size()));
            if (added) {
                pending.push_back(createLevels(ctx, *t.image, bytes));
                g.images.push_back(pending.back().texture);
            }
            g.imageOf.push_back(it->second);
            g.samplers.push_back(createSampler(ctx, t.sampler, uint32_t(t.image->levels.size())));
        }
        uploadAll(ctx, pending, bytes);
    } catch (...) {
        // The textures made so far are in g (white first), whether or not the upload ran.
        destroyTextures(ctx, g);
        throw;
    }
    return g;
}

void destroyTextures(Context& ctx, GpuTextures& g) {
    for (VkSampler s : g.samplers)
        vkDestroySampler(ctx.device, s, nullptr);
    for (Texture& t : g.images)
        destroyTexture(ctx, t);
    if (g.whiteSampler) vkDestroySampler(ctx.device, g.whiteSampler, nullptr);
    destroyTexture(ctx, g.white);
    g = GpuTextures{};
}

VkDescriptorImageInfo textureDescriptor(const GpuTextures& g, int index) {
    if (index >= 0 && size_t(index) < g.samplers.size())
        return {g.samplers[size_t(index)], g.images[g.imageOf[size_t(index)]].view,
                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    return {g.whiteSampler, g.white.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
}

} // namespace pl
