#include "render/gpu_textures.h"
#include "core/error.h"

#include <algorithm>
#include <cstring>
#include <functional>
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

// The staging buffer's size: textures go up in batches of at most this many bytes, a big level in bands of
// rows, so that uploading never holds a second copy of the scene's textures (docs/security.md, "Textures").
constexpr VkDeviceSize kStagingBytes = VkDeviceSize(8) << 20;

struct PendingImage {
    Texture texture;
    const TextureLevels* levels = nullptr;
};

PendingImage createLevels(Context& ctx, const TextureLevels& t) {
    const VkFormat format = t.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
    const Rgba8Image& base = *t.base;
    PendingImage p;
    p.levels = &t;
    p.texture = createTexture(ctx, base.width, base.height, format,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                              VK_IMAGE_ASPECT_COLOR_BIT, VK_SAMPLE_COUNT_1_BIT, uint32_t(t.count()));
    return p;
}

// One band of rows of one level, copied from the staging buffer.
struct BandCopy {
    VkImage image;
    VkBufferImageCopy region;
};

void recordLayouts(VkCommandBuffer cmd, const std::vector<PendingImage>& images, bool toTransfer) {
    for (const PendingImage& p : images) {
        const Texture& tex = p.texture;
        if (toTransfer)
            imageBarrier(cmd, {.image = tex.image,
                               .from = VK_IMAGE_LAYOUT_UNDEFINED,
                               .to = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                               .before = {VK_PIPELINE_STAGE_2_NONE, 0},
                               .after = {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT},
                               .mipLevels = tex.mipLevels});
        else
            imageBarrier(
                cmd, {.image = tex.image,
                      .from = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      .to = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                      .before = {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT},
                      .after = {VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT},
                      .mipLevels = tex.mipLevels});
    }
}

// Every image's levels through one staging buffer, batch by batch, then to shader-read layout; `uploaded`
// hears of each image as soon as the device holds it.
void uploadAll(Context& ctx, const std::vector<PendingImage>& images,
               const std::function<void(const TextureLevels&)>& uploaded) {
    VkDeviceSize largestRow = 4;
    for (const PendingImage& p : images)
        largestRow = std::max<VkDeviceSize>(largestRow, VkDeviceSize(p.levels->base->width) * 4);
    Buffer staging =
        createHostBuffer(ctx, std::max(kStagingBytes, largestRow), VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    std::vector<BandCopy> batch;
    VkDeviceSize used = 0;
    bool first = true;
    auto flush = [&](bool last) {
        submitOnce(ctx, [&](VkCommandBuffer cmd) {
            if (first) recordLayouts(cmd, images, true);
            for (const BandCopy& b : batch)
                vkCmdCopyBufferToImage(cmd, staging.buffer, b.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                                       &b.region);
            if (last) recordLayouts(cmd, images, false);
        });
        first = false;
        batch.clear();
        used = 0;
    };
    try {
        for (size_t i = 0; i < images.size(); ++i) {
            const PendingImage& p = images[i];
            for (uint32_t level = 0; level < p.levels->count(); ++level) {
                const Rgba8Image& l = p.levels->level(level);
                const VkDeviceSize rowBytes = VkDeviceSize(l.width) * 4;
                for (uint32_t row = 0; row < l.height;) {
                    if (staging.size - used < rowBytes) flush(false);
                    const uint32_t rows =
                        uint32_t(std::min<VkDeviceSize>(l.height - row, (staging.size - used) / rowBytes));
                    std::memcpy(static_cast<uint8_t*>(staging.mapped) + used, &l.rgba[size_t(row) * rowBytes],
                                size_t(rows * rowBytes));
                    VkBufferImageCopy region{};
                    region.bufferOffset = used; // 4-byte texels keep offsets aligned
                    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
                    region.imageOffset = {0, int32_t(row), 0};
                    region.imageExtent = {l.width, rows, 1};
                    batch.push_back({p.texture.image, region});
                    used += rows * rowBytes;
                    row += rows;
                }
            }
            // Each image ends its batch, so that its host levels can go now rather than after the last.
            if (uploaded || i + 1 == images.size()) flush(i + 1 == images.size());
            if (uploaded) uploaded(*p.levels);
        }
    } catch (...) {
        destroyBuffer(ctx, staging);
        throw;
    }
    destroyBuffer(ctx, staging);
}

} // namespace

GpuTextures uploadTextures(Context& ctx, const Scene& scene,
                           const std::function<void(const TextureLevels&)>& uploaded) {
    GpuTextures g;
    std::vector<PendingImage> pending;
    TextureLevels white;
    white.base = std::make_shared<const Rgba8Image>(Rgba8Image{1, 1, {255, 255, 255, 255}});
    white.name = "the white texture";
    requireTexturesFit(scene, ctx.properties.limits.maxImageDimension2D, ctx.properties.deviceName);
    try {
        pending.push_back(createLevels(ctx, white));
        g.white = pending.back().texture;
        g.whiteSampler = createSampler(ctx, Sampler{}, 1);
        std::map<const TextureLevels*, uint32_t> imageIndex;
        for (const SceneTexture& t : scene.textures) {
            auto [it, added] = imageIndex.try_emplace(t.image.get(), uint32_t(g.images.size()));
            if (added) {
                pending.push_back(createLevels(ctx, *t.image));
                g.images.push_back(pending.back().texture);
            }
            g.imageOf.push_back(it->second);
            g.samplers.push_back(createSampler(ctx, t.sampler, uint32_t(t.image->count())));
        }
        uploadAll(ctx, pending, uploaded);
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

void requireTexturesFit(const Scene& scene, uint32_t maxImageDimension2D, const std::string& deviceName) {
    for (const SceneTexture& t : scene.textures) {
        const Rgba8Image& base = *t.image->base;
        if (base.width > maxImageDimension2D || base.height > maxImageDimension2D)
            throw Error(t.image->name + ": texture " + std::to_string(base.width) + "x" +
                        std::to_string(base.height) + " is larger than " + deviceName +
                        " allows (maxImageDimension2D " + std::to_string(maxImageDimension2D) + ")");
    }
}

} // namespace pl
