#pragma once
// The window's swapchain: created for the surface's current framebuffer size, recreated when it changes.
#include "vulkan/vk_context.h"

#include <vector>

namespace pl {

struct Swapchain {
    VkSwapchainKHR swapchain = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{0, 0};
    std::vector<VkImage> images;
    std::vector<VkImageView> views;
    std::vector<VkSemaphore> renderFinished; // one per image: presentation may still wait on it
    bool readable = false; // its images can be copied from (a screenshot of what the window shows)
};

// FIFO (vsync) when vsync, else MAILBOX or IMMEDIATE where offered. `old` is retired into the new one.
Swapchain createSwapchain(Context& ctx, VkSurfaceKHR surface, VkExtent2D framebuffer, bool vsync,
                          VkSwapchainKHR old = VK_NULL_HANDLE);
void destroySwapchain(Context& ctx, Swapchain& swapchain);

} // namespace pl
