#pragma once
// The images a frame renders into and the scene pass around its draws, for both the renderer and the lab
// shaders' renderer.
#include "core/shading.h"
#include "vulkan/vk_resources.h"

#include <glm/glm.hpp>

namespace pl {

// The targets one frame renders into. Analysis targets (headless output, tests, accuracy): linear RGBA32F
// color, so that the PFM is unclamped, and a triangle-id attachment. Display targets (the viewer, frame
// timing): RGBA8 color and no ids, the format a window shows, at a third of the bytes per pixel.
struct RenderTargets {
    Texture color, ids, depth;
    // With MSAA: the multisampled attachments, resolved into color and ids (average, and sample 0 for ids).
    Texture colorMS, idsMS;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    bool display = false;
    // The color image is a swapchain's (the viewer draws on it directly): it is left a color attachment for
    // what is drawn over it, not made ready for a copy.
    bool onSwapchain = false;
    Buffer readback; // color then ids, host-visible, for the headless path
};

constexpr VkFormat kDisplayFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kIdFormat = VK_FORMAT_R32_UINT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

RenderTargets createTargets(Context& ctx, const FrameSettings& settings);
void destroyTargets(Context& ctx, RenderTargets& targets);

// The scene pass's frame around the draws, for the lab shaders' pipeline too: targets cleared (color to the
// background, ids to kBackgroundId, depth to the far plane), rendering begun with that many color attachments
// (1: color only), the viewport set with +y up; and at its end color and ids in TRANSFER_SRC layout.
void beginScenePass(VkCommandBuffer cmd, const RenderTargets& targets, const glm::dvec3& background,
                    uint32_t colorAttachments);
void endScenePass(VkCommandBuffer cmd, const RenderTargets& targets);

// Copies color (and ids) of targets into their readback buffer, visible to the host once the submit's fence
// is done.
void recordReadback(VkCommandBuffer cmd, const RenderTargets& targets, bool ids);
// One texel of the color, at the start of the readback buffer: what the viewer's pinned pixel needs.
void recordTexelReadback(VkCommandBuffer cmd, const RenderTargets& targets, uint32_t x, uint32_t y);

} // namespace pl
