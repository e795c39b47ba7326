#include "vulkan/vk_resources.h"
#include "core/huge_pages.h"
#include "core/error.h"

namespace pl {
namespace {

uint32_t memoryType(const Context& ctx, uint32_t typeBits, VkMemoryPropertyFlags wanted) {
    for (uint32_t i = 0; i < ctx.memory.memoryTypeCount; ++i)
        if ((typeBits & (1u << i)) && (ctx.memory.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    throw Error("no suitable Vulkan memory type");
}

VkDeviceMemory allocate(Context& ctx, VkMemoryRequirements req, VkMemoryPropertyFlags wanted) {
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = memoryType(ctx, req.memoryTypeBits, wanted);
    VkDeviceMemory memory;
    PL_VK(vkAllocateMemory(ctx.device, &info, nullptr, &memory));
    return memory;
}

} // namespace

Buffer createHostBuffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage) {
    Buffer b;
    b.size = size;
    try {
        VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        info.size = size;
        info.usage = usage;
        info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        PL_VK(vkCreateBuffer(ctx.device, &info, nullptr, &b.buffer));
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(ctx.device, b.buffer, &req);
        b.memory =
            allocate(ctx, req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        PL_VK(vkBindBufferMemory(ctx.device, b.buffer, b.memory, 0));
        PL_VK(vkMapMemory(ctx.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
        adviseHugePages(b.mapped, size_t(size)); // the host writes it first: a big scene's vertices
    } catch (...) {
        destroyBuffer(ctx, b); // nothing half-made outlives a failed call
        throw;
    }
    return b;
}

void destroyBuffer(Context& ctx, Buffer& b) {
    if (b.buffer) vkDestroyBuffer(ctx.device, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(ctx.device, b.memory, nullptr);
    b = {};
}

namespace {

VkImageCreateInfo textureInfo(uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                              VkSampleCountFlagBits samples, uint32_t mipLevels = 1) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {width, height, 1};
    info.mipLevels = mipLevels;
    info.arrayLayers = 1;
    info.samples = samples;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    return info;
}

} // namespace

VkDeviceSize textureBytes(Context& ctx, uint32_t width, uint32_t height, VkFormat format,
                          VkImageUsageFlags usage, VkSampleCountFlagBits samples) {
    VkImageCreateInfo info = textureInfo(width, height, format, usage, samples);
    VkDeviceImageMemoryRequirements query{VK_STRUCTURE_TYPE_DEVICE_IMAGE_MEMORY_REQUIREMENTS};
    query.pCreateInfo = &info;
    VkMemoryRequirements2 req{VK_STRUCTURE_TYPE_MEMORY_REQUIREMENTS_2};
    vkGetDeviceImageMemoryRequirements(ctx.device, &query, &req);
    return req.memoryRequirements.size;
}

namespace {

// The image `info` describes, its memory of the `wanted` kind (mapped where that is host-visible), and a view
// of all its levels; whole or not at all.
Texture createImageTexture(Context& ctx, const VkImageCreateInfo& info, VkImageAspectFlags aspect,
                           VkMemoryPropertyFlags wanted) {
    Texture t;
    t.format = info.format;
    t.width = info.extent.width;
    t.height = info.extent.height;
    t.mipLevels = info.mipLevels;
    try {
        PL_VK(vkCreateImage(ctx.device, &info, nullptr, &t.image));
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(ctx.device, t.image, &req);
        t.memory = allocate(ctx, req, wanted);
        PL_VK(vkBindImageMemory(ctx.device, t.image, t.memory, 0));
        if (wanted & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
            PL_VK(vkMapMemory(ctx.device, t.memory, 0, VK_WHOLE_SIZE, 0, &t.mapped));
        VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = t.image;
        view.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view.format = info.format;
        view.subresourceRange = {aspect, 0, info.mipLevels, 0, 1};
        PL_VK(vkCreateImageView(ctx.device, &view, nullptr, &t.view));
    } catch (...) {
        destroyTexture(ctx, t);
        throw;
    }
    return t;
}

} // namespace

Texture createTexture(Context& ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                      VkImageAspectFlags aspect, VkSampleCountFlagBits samples, uint32_t mipLevels) {
    return createImageTexture(ctx, textureInfo(width, height, format, usage, samples, mipLevels), aspect,
                              VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
}

bool canCreateHostTexture(Context& ctx, uint32_t width, uint32_t height, VkFormat format,
                          uint32_t mipLevels) {
    VkFormatProperties features;
    vkGetPhysicalDeviceFormatProperties(ctx.physicalDevice, format, &features);
    const VkFormatFeatureFlags sampled =
        VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    if ((features.linearTilingFeatures & sampled) != sampled) return false;
    VkImageFormatProperties limits;
    if (vkGetPhysicalDeviceImageFormatProperties(ctx.physicalDevice, format, VK_IMAGE_TYPE_2D,
                                                 VK_IMAGE_TILING_LINEAR, VK_IMAGE_USAGE_SAMPLED_BIT, 0,
                                                 &limits) != VK_SUCCESS)
        return false;
    return limits.maxMipLevels >= mipLevels && limits.maxExtent.width >= width &&
           limits.maxExtent.height >= height && (limits.sampleCounts & VK_SAMPLE_COUNT_1_BIT);
}

Texture createHostTexture(Context& ctx, uint32_t width, uint32_t height, VkFormat format,
                          uint32_t mipLevels) {
    VkImageCreateInfo info =
        textureInfo(width, height, format, VK_IMAGE_USAGE_SAMPLED_BIT, VK_SAMPLE_COUNT_1_BIT, mipLevels);
    info.tiling = VK_IMAGE_TILING_LINEAR;
    info.initialLayout = VK_IMAGE_LAYOUT_PREINITIALIZED; // what the host writes is kept by the transition
    return createImageTexture(ctx, info, VK_IMAGE_ASPECT_COLOR_BIT,
                              VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
}

void destroyTexture(Context& ctx, Texture& t) {
    if (t.view) vkDestroyImageView(ctx.device, t.view, nullptr);
    if (t.image) vkDestroyImage(ctx.device, t.image, nullptr);
    if (t.memory) vkFreeMemory(ctx.device, t.memory, nullptr);
    t = {};
}

void imageBarrier(VkCommandBuffer cmd, const ImageTransition& t) {
    VkImageMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    barrier.srcStageMask = t.before.stages;
    barrier.srcAccessMask = t.before.access;
    barrier.dstStageMask = t.after.stages;
    barrier.dstAccessMask = t.after.access;
    barrier.oldLayout = t.from;
    barrier.newLayout = t.to;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = t.image;
    barrier.subresourceRange = {t.aspect, 0, t.mipLevels, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &barrier;
    vkCmdPipelineBarrier2(cmd, &dep);
}

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    barrier.srcStageMask = srcStage;
    barrier.srcAccessMask = srcAccess;
    barrier.dstStageMask = dstStage;
    barrier.dstAccessMask = dstAccess;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &barrier;
    vkCmdPipelineBarrier2(cmd, &dep);
}

} // namespace pl
