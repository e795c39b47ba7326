#include "render/gpu_textures.h"
#include "core/error.h"
#include "core/huge_pages.h"

#include <algorithm>
#include <array>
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
    bool inPlace = false; // a host texture, its levels written into its memory (writeInPlace)
};

// A CPU device (lavapipe) keeps every image linear in the memory the host sees, so an image it can create
// linear and mapped takes its levels in place: one copy of each texel instead of two, through a staging
// buffer and the device's copy. A GPU samples a linear image slowly, and keeps its own copy where it can.
PendingImage createLevels(Context& ctx, const TextureLevels& t, bool staged) {
    const VkFormat format = t.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
    const Rgba8Image& base = *t.base;
    const uint32_t levels = uint32_t(t.count());
    PendingImage p;
    p.levels = &t;
    p.inPlace = !staged && ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU &&
                canCreateHostTexture(ctx, base.width, base.height, format, levels);
    p.texture = p.inPlace ? createHostTexture(ctx, base.width, base.height, format, levels)
                          : createTexture(ctx, base.width, base.height, format,
                                          VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                          VK_IMAGE_ASPECT_COLOR_BIT, VK_SAMPLE_COUNT_1_BIT, levels);
    return p;
}

// A host texture's levels, each row at the device's pitch for it.
void writeInPlace(Context& ctx, const PendingImage& p) {
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx.device, p.texture.image, &req);
    adviseHugePages(p.texture.mapped, size_t(req.size));
    for (uint32_t level = 0; level < p.levels->count(); ++level) {
        const Rgba8Image& l = p.levels->level(level);
        const VkImageSubresource subresource{VK_IMAGE_ASPECT_COLOR_BIT, level, 0};
        VkSubresourceLayout layout;
        vkGetImageSubresourceLayout(ctx.device, p.texture.image, &subresource, &layout);
        const size_t rowBytes = size_t(l.width) * 4;
        const VkDeviceSize room = layout.offset <= req.size ? req.size - layout.offset : 0;
        if (layout.rowPitch < rowBytes || room < rowBytes ||
            (room - rowBytes) / layout.rowPitch < l.height - 1)
            throw Error(p.levels->name + ": the device laid out mip level " + std::to_string(level) +
                        " past the image's memory");
        auto* out = static_cast<uint8_t*>(p.texture.mapped) + layout.offset;
        if (layout.rowPitch == rowBytes)
            std::memcpy(out, l.rgba.data(), rowBytes * l.height);
        else
            for (uint32_t y = 0; y < l.height; ++y)
                std::memcpy(out + y * layout.rowPitch, &l.rgba[y * rowBytes], rowBytes);
    }
}

// One band of rows of one level, copied from the staging buffer.
struct BandCopy {
    VkImage image;
    VkBufferImageCopy region;
};

// The first batch's transitions (toTransfer), or the last one's. A host texture is written before the first
// batch is submitted, which makes the host's writes visible to the device, and goes to shader-read there.
void recordLayouts(VkCommandBuffer cmd, const std::vector<PendingImage>& images, bool toTransfer) {
    for (const PendingImage& p : images) {
        const Texture& tex = p.texture;
        if (p.inPlace) {
            if (toTransfer)
                imageBarrier(cmd, {.image = tex.image,
                                   .from = VK_IMAGE_LAYOUT_PREINITIALIZED,
                                   .to = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                   .before = {VK_PIPELINE_STAGE_2_NONE, 0},
                                   .after = {VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                             VK_ACCESS_2_SHADER_SAMPLED_READ_BIT},
                                   .mipLevels = tex.mipLevels});
        } else if (toTransfer)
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

// One of the two staging buffers that take turns: the host fills one while the device copies from the other,
// so that where the device copies on a thread or engine of its own, the two copies of each texel overlap.
struct StagingTurn {
    Buffer staging;
    CommandSlot slot;
    bool inFlight = false;
    std::vector<BandCopy> batch;
    VkDeviceSize used = 0;
    std::vector<const TextureLevels*> ended; // images whose last band is in this turn's batch
};

// Every image's levels, a host texture's in place and the others through the two staging buffers batch by
// batch, then all to shader-read layout; `uploaded` hears of each image as soon as the device holds it.
void uploadAll(Context& ctx, const std::vector<PendingImage>& images,
               const std::function<void(const TextureLevels&)>& uploaded) {
    VkDeviceSize largestRow = 4;
    for (const PendingImage& p : images)
        if (!p.inPlace)
            largestRow = std::max<VkDeviceSize>(largestRow, VkDeviceSize(p.levels->base->width) * 4);
    const bool anyStaged =
        std::any_of(images.begin(), images.end(), [](const PendingImage& p) { return !p.inPlace; });
    std::array<StagingTurn, 2> turns;
    auto finish = [&](StagingTurn& t) {
        if (!t.inFlight) return;
        t.inFlight = false;
        PL_VK(vkWaitForFences(ctx.device, 1, &t.slot.fence, VK_TRUE, UINT64_MAX));
        PL_VK(vkResetFences(ctx.device, 1, &t.slot.fence));
        for (const TextureLevels* levels : t.ended)
            if (uploaded) uploaded(*levels);
        t.ended.clear();
    };
    size_t current = 0;
    bool first = true;
    auto flush = [&](bool last) {
        StagingTurn& t = turns[current];
        beginCommands(t.slot);
        if (first) recordLayouts(t.slot.cmd, images, true);
        for (const BandCopy& b : t.batch)
            vkCmdCopyBufferToImage(t.slot.cmd, t.staging.buffer, b.image,
                                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &b.region);
        if (last) recordLayouts(t.slot.cmd, images, false);
        submitCommands(ctx, t.slot);
        t.inFlight = true;
        first = false;
        t.batch.clear();
        t.used = 0;
        current ^= 1;
        finish(turns[current]); // the next batch's buffer, free once its copies are done
    };
    try {
        for (StagingTurn& t : turns) {
            t.staging = createHostBuffer(ctx, anyStaged ? std::max(kStagingBytes, largestRow) : 4,
                                         VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
            t.slot = createCommandSlot(ctx);
        }
        for (const PendingImage& p : images)
            if (p.inPlace) {
                writeInPlace(ctx, p);
                if (uploaded) uploaded(*p.levels);
            }
        for (const PendingImage& p : images) {
            if (p.inPlace) continue;
            for (uint32_t level = 0; level < p.levels->count(); ++level) {
                const Rgba8Image& l = p.levels->level(level);
                const VkDeviceSize rowBytes = VkDeviceSize(l.width) * 4;
                for (uint32_t row = 0; row < l.height;) {
                    if (turns[current].staging.size - turns[current].used < rowBytes) flush(false);
                    StagingTurn& t = turns[current];
                    const uint32_t rows = uint32_t(
                        std::min<VkDeviceSize>(l.height - row, (t.staging.size - t.used) / rowBytes));
                    std::memcpy(static_cast<uint8_t*>(t.staging.mapped) + t.used,
                                &l.rgba[size_t(row) * rowBytes], size_t(rows * rowBytes));
                    VkBufferImageCopy region{};
                    region.bufferOffset = t.used; // 4-byte texels keep offsets aligned
                    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
                    region.imageOffset = {0, int32_t(row), 0};
                    region.imageExtent = {l.width, rows, 1};
                    t.batch.push_back({p.texture.image, region});
                    t.used += rows * rowBytes;
                    row += rows;
                }
            }
            turns[current].ended.push_back(p.levels);
            // Each image ends its batch, so that its host levels can go as soon as it is copied.
            if (uploaded) flush(false);
        }
        flush(true); // what is left, and every image to shader-read
        for (size_t k = 0; k < turns.size(); ++k)
            finish(turns[(current + k) % turns.size()]); // the earlier batch first: images in their order
    } catch (...) {
        for (StagingTurn& t : turns) {
            if (t.inFlight) vkWaitForFences(ctx.device, 1, &t.slot.fence, VK_TRUE, UINT64_MAX);
            if (t.slot.cmd) destroyCommandSlot(ctx, t.slot);
            destroyBuffer(ctx, t.staging);
        }
        throw;
    }
    for (StagingTurn& t : turns) {
        destroyCommandSlot(ctx, t.slot);
        destroyBuffer(ctx, t.staging);
    }
}

} // namespace

GpuTextures uploadTextures(Context& ctx, const Scene& scene,
                           const std::function<void(const TextureLevels&)>& uploaded, bool staged) {
    GpuTextures g;
    std::vector<PendingImage> pending;
    TextureLevels white;
    white.base = std::make_shared<const Rgba8Image>(Rgba8Image{1, 1, {255, 255, 255, 255}});
    white.name = "the white texture";
    requireTexturesFit(scene, ctx.properties.limits.maxImageDimension2D, ctx.properties.deviceName);
    try {
        pending.push_back(createLevels(ctx, white, staged));
        g.white = pending.back().texture;
        g.whiteSampler = createSampler(ctx, Sampler{}, 1);
        std::map<const TextureLevels*, uint32_t> imageIndex;
        for (const SceneTexture& t : scene.textures) {
            auto [it, added] = imageIndex.try_emplace(t.image.get(), uint32_t(g.images.size()));
            if (added) {
                pending.push_back(createLevels(ctx, *t.image, staged));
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
