#include "render/targets.h"
#include "core/error.h"

#include <cstdio>
#include <string>

namespace pl {

namespace {

std::string gib(VkDeviceSize bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f GiB", double(bytes) / double(1ull << 30));
    return text;
}

// Refuses, in one line and before anything is made, a frame the device cannot hold: larger than its image
// limit, an attachment larger than its largest allocation, or all of them past its device-local memory.
void checkTargetsFit(Context& ctx, const FrameSettings& settings, const RenderTargets& t,
                     VkFormat colorFormat) {
    const uint32_t width = settings.width, height = settings.height;
    const std::string size = "--size " + std::to_string(width) + "x" + std::to_string(height);
    const std::string device = ctx.properties.deviceName;
    const uint32_t maxSide = ctx.properties.limits.maxImageDimension2D;
    if (width > maxSide || height > maxSide)
        throw Error(size + ": " + device + " draws images of at most " + std::to_string(maxSide) +
                    " pixels a side");
    struct Attachment {
        const char* name;
        VkFormat format;
        VkSampleCountFlagBits samples;
        VkImageUsageFlags usage;
    };
    const VkImageUsageFlags color = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    std::vector<Attachment> attachments = {
        {"color", colorFormat, VK_SAMPLE_COUNT_1_BIT, color},
        {"depth", kDepthFormat, t.samples, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT}};
    if (!t.display) attachments.push_back({"triangle-id", kIdFormat, VK_SAMPLE_COUNT_1_BIT, color});
    if (t.samples != VK_SAMPLE_COUNT_1_BIT) {
        attachments.push_back(
            {"multisampled color", colorFormat, t.samples, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
        if (!t.display)
            attachments.push_back(
                {"multisampled id", kIdFormat, t.samples, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
    }
    VkDeviceSize total = VkDeviceSize(width) * height * (t.display ? 4 : 16 + 4); // the readback buffer
    for (const Attachment& a : attachments) {
        VkImageFormatProperties limits{};
        if (vkGetPhysicalDeviceImageFormatProperties(ctx.physicalDevice, a.format, VK_IMAGE_TYPE_2D,
                                                     VK_IMAGE_TILING_OPTIMAL, a.usage, 0,
                                                     &limits) != VK_SUCCESS)
            throw Error(device + " has no " + a.name + " target of the format phonglab draws");
        VkDeviceSize bytes = textureBytes(ctx, width, height, a.format, a.usage, a.samples);
        if (width > limits.maxExtent.width || height > limits.maxExtent.height ||
            bytes > limits.maxResourceSize)
            throw Error(size + ": the " + a.name + " target needs " + std::to_string(bytes) + " bytes; " +
                        device + " allows one image at most " + std::to_string(limits.maxResourceSize));
        if (ctx.maxAllocationSize && bytes > ctx.maxAllocationSize)
            throw Error(size + ": the " + a.name + " target needs " + std::to_string(bytes) + " bytes; " +
                        device + " allocates at most " + std::to_string(ctx.maxAllocationSize) + " at once");
        total += bytes;
    }
    VkDeviceSize heap = 0;
    for (uint32_t i = 0; i < ctx.memory.memoryHeapCount; ++i)
        if (ctx.memory.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            heap = std::max(heap, ctx.memory.memoryHeaps[i].size);
    if (heap && total > heap)
        throw Error(size + ": the frame's targets need " + gib(total) + ", more than the " + gib(heap) +
                    " of memory of " + device);
}

void makeTargets(Context& ctx, const FrameSettings& settings, VkFormat colorFormat, RenderTargets& t) {
    const uint32_t width = settings.width, height = settings.height;
    const bool msaa = t.samples != VK_SAMPLE_COUNT_1_BIT;
    VkImageUsageFlags colorUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    t.color = createTexture(ctx, width, height, colorFormat, colorUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    if (!t.display)
        t.ids = createTexture(ctx, width, height, kIdFormat, colorUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    if (msaa) {
        t.colorMS = createTexture(ctx, width, height, colorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, t.samples);
        if (!t.display)
            t.idsMS = createTexture(ctx, width, height, kIdFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                    VK_IMAGE_ASPECT_COLOR_BIT, t.samples);
    }
    t.depth = createTexture(ctx, width, height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                            VK_IMAGE_ASPECT_DEPTH_BIT, t.samples);
    t.readback = createHostBuffer(ctx, VkDeviceSize(width) * height * (t.display ? 4 : 16 + 4),
                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT);
}

} // namespace

RenderTargets createTargets(Context& ctx, const FrameSettings& settings) {
    RenderTargets t;
    t.samples = settings.msaa >= 4 ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT;
    t.display = settings.display;
    const VkFormat colorFormat = t.display ? kDisplayFormat : kColorFormat;
    checkTargetsFit(ctx, settings, t, colorFormat);
    try {
        makeTargets(ctx, settings, colorFormat, t);
    } catch (...) {
        destroyTargets(ctx, t);
        throw;
    }
    return t;
}

void destroyTargets(Context& ctx, RenderTargets& t) {
    destroyTexture(ctx, t.color);
    destroyTexture(ctx, t.ids);
    destroyTexture(ctx, t.colorMS);
    destroyTexture(ctx, t.idsMS);
    destroyTexture(ctx, t.depth);
    destroyBuffer(ctx, t.readback);
}

void beginScenePass(VkCommandBuffer cmd, const RenderTargets& t, const glm::dvec3& background,
                    uint32_t colorAttachments) {
    const VkPipelineStageFlags2 colorStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    const VkPipelineStageFlags2 depthStages =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    // Previous contents are cleared, so UNDEFINED is the honest old layout; the wait covers an earlier
    // frame's copy.
    const bool msaa = t.samples != VK_SAMPLE_COUNT_1_BIT;
    for (VkImage image : {t.color.image, t.ids.image, t.colorMS.image, t.idsMS.image})
        if (image)
            imageBarrier(cmd, {.image = image,
                               .from = VK_IMAGE_LAYOUT_UNDEFINED,
                               .to = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                               .before = {VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0},
                               .after = {colorStage, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT}});
    imageBarrier(cmd, {.image = t.depth.image,
                       .aspect = VK_IMAGE_ASPECT_DEPTH_BIT,
                       .from = VK_IMAGE_LAYOUT_UNDEFINED,
                       .to = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                       .before = {depthStages, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT},
                       .after = {depthStages, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                                                  VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT}});

    VkRenderingAttachmentInfo colors[2] = {};
    for (int i = 0; i < 2; ++i) {
        colors[i].sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO;
        const Texture& single = i == 0 ? t.color : t.ids;
        colors[i].imageView = msaa ? (i == 0 ? t.colorMS.view : t.idsMS.view) : single.view;
        colors[i].imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        colors[i].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        colors[i].storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
        if (msaa) { // colors average over the samples; an id cannot, so it takes sample 0
            colors[i].resolveMode = i == 0 ? VK_RESOLVE_MODE_AVERAGE_BIT : VK_RESOLVE_MODE_SAMPLE_ZERO_BIT;
            colors[i].resolveImageView = single.view;
            colors[i].resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        }
    }
    const glm::dvec3& bg = background;
    colors[0].clearValue.color = {{float(bg.x), float(bg.y), float(bg.z), 1.0f}};
    colors[1].clearValue.color.uint32[0] = kBackgroundId;
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth.imageView = t.depth.view;
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.clearValue.depthStencil = {0.0f, 0}; // reverse-Z: 0 is the far plane
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {t.color.width, t.color.height}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = colorAttachments;
    rendering.pColorAttachments = colors;
    rendering.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &rendering);

    // A negative height puts +y up, as in the lab's OpenGL, and keeps counter-clockwise as the front face.
    VkViewport viewport{0.0f, float(t.color.height), float(t.color.width), -float(t.color.height), 0.0f,
                        1.0f};
    VkRect2D scissor{{0, 0}, {t.color.width, t.color.height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
}

void endScenePass(VkCommandBuffer cmd, const RenderTargets& t) {
    vkCmdEndRendering(cmd);
    for (VkImage image : {t.onSwapchain ? VK_NULL_HANDLE : t.color.image, t.ids.image})
        if (image)
            imageBarrier(cmd, {.image = image,
                               .from = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                               .to = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               .before = {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                          VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT},
                               .after = {VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT}});
}

// Make the transfer writes visible to the host before the fence lets us read the mapped buffer.
static void readbackToHost(VkCommandBuffer cmd) {
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

void recordReadback(VkCommandBuffer cmd, const RenderTargets& t, bool ids) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {t.color.width, t.color.height, 1};
    vkCmdCopyImageToBuffer(cmd, t.color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1,
                           &region);
    if (ids && t.ids.image) {
        region.bufferOffset = VkDeviceSize(t.color.width) * t.color.height * 16;
        vkCmdCopyImageToBuffer(cmd, t.ids.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1,
                               &region);
    }
    readbackToHost(cmd);
}

void recordTexelReadback(VkCommandBuffer cmd, const RenderTargets& t, uint32_t x, uint32_t y) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageOffset = {int32_t(x), int32_t(y), 0};
    region.imageExtent = {1, 1, 1};
    vkCmdCopyImageToBuffer(cmd, t.color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1,
                           &region);
    readbackToHost(cmd);
}

} // namespace pl
