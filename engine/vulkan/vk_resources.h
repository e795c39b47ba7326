#pragma once
// Buffers, images and the barriers between their uses: plain structs and free functions.
#include "vulkan/vk_context.h"

namespace pl {

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr; // host-visible buffers stay mapped for their whole life
};

struct Texture {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    uint32_t width = 0, height = 0;
    uint32_t mipLevels = 1;
    void* mapped = nullptr; // a host texture's memory (createHostTexture)
};

// Host-visible and coherent: simple and fast enough on lavapipe and integrated GPUs, where all memory is
// shared. Creation either succeeds whole or releases what it made before it throws.
Buffer createHostBuffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage);
void destroyBuffer(Context& ctx, Buffer& buffer);

Texture createTexture(Context& ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                      VkImageAspectFlags aspect, VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT,
                      uint32_t mipLevels = 1);
// A sampled texture in host-visible memory, linear, in VK_IMAGE_LAYOUT_PREINITIALIZED and mapped
// (`mapped`), for the host to write its levels in place, where canCreateHostTexture says the device offers
// it.
Texture createHostTexture(Context& ctx, uint32_t width, uint32_t height, VkFormat format, uint32_t mipLevels);
bool canCreateHostTexture(Context& ctx, uint32_t width, uint32_t height, VkFormat format, uint32_t mipLevels);
void destroyTexture(Context& ctx, Texture& texture);
// The device memory such a texture would take, asked before creating it.
VkDeviceSize textureBytes(Context& ctx, uint32_t width, uint32_t height, VkFormat format,
                          VkImageUsageFlags usage, VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT);

// One side of a dependency: the stages, and the memory accesses in them.
struct BarrierScope {
    VkPipelineStageFlags2 stages = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 access = VK_ACCESS_2_NONE;
};
// One image layout transition with synchronization2 masks, its fields named at each call (designated
// initializers) so that no two of them can be swapped unseen: `before` is what must be done with the image,
// `after` what waits for it.
struct ImageTransition {
    VkImage image = VK_NULL_HANDLE;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
    VkImageLayout from = VK_IMAGE_LAYOUT_UNDEFINED, to = VK_IMAGE_LAYOUT_UNDEFINED;
    BarrierScope before, after;
    uint32_t mipLevels = 1;
};
void imageBarrier(VkCommandBuffer cmd, const ImageTransition& transition);

// A global memory dependency, e.g. transfer writes -> host reads before mapping a readback buffer.
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);

} // namespace pl
