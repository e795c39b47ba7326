#include "vulkan/vk_swapchain.h"
#include "core/error.h"

#include <algorithm>

namespace pl {

Swapchain createSwapchain(Context& ctx, VkSurfaceKHR surface, VkExtent2D framebuffer, bool vsync,
                          VkSwapchainKHR old) {
    VkBool32 supported = VK_FALSE;
    PL_VK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice, ctx.queueFamily, surface, &supported));
    if (!supported) throw Error(std::string(ctx.properties.deviceName) + " cannot present to this window");
    VkSurfaceCapabilitiesKHR caps;
    PL_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice, surface, &caps));
    uint32_t count = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, surface, &count, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(count);
    vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, surface, &count, formats.data());
    // A UNORM format: the lab's framebuffer has no gamma curve, and the blit from float must not add one.
    VkSurfaceFormatKHR chosen = formats.at(0);
    for (const auto& f : formats)
        if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
            chosen = f;
            break;
        }
    vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, surface, &count, nullptr);
    std::vector<VkPresentModeKHR> modes(count);
    vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, surface, &count, modes.data());
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR; // always available
    if (!vsync)
        for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
            if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
                mode = m;
                break;
            }

    Swapchain s;
    s.format = chosen.format;
    // The surface decides the extent when it knows it; otherwise the framebuffer size (in pixels, not window
    // coordinates, so HiDPI displays get full resolution).
    s.extent = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : framebuffer;
    s.extent.width = std::clamp(s.extent.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    s.extent.height = std::clamp(s.extent.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    uint32_t imageCount = caps.minImageCount + 1;
    if (caps.maxImageCount) imageCount = std::min(imageCount, caps.maxImageCount);

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface;
    info.minImageCount = imageCount;
    info.imageFormat = chosen.format;
    info.imageColorSpace = chosen.colorSpace;
    info.imageExtent = s.extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    s.readable = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
    if (s.readable) info.imageUsage |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    info.presentMode = mode;
    info.clipped = VK_TRUE;
    info.oldSwapchain = old;
    PL_VK(vkCreateSwapchainKHR(ctx.device, &info, nullptr, &s.swapchain));

    vkGetSwapchainImagesKHR(ctx.device, s.swapchain, &count, nullptr);
    s.images.resize(count);
    vkGetSwapchainImagesKHR(ctx.device, s.swapchain, &count, s.images.data());
    for (VkImage image : s.images) {
        VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = image;
        view.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view.format = s.format;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView v;
        PL_VK(vkCreateImageView(ctx.device, &view, nullptr, &v));
        s.views.push_back(v);
        VkSemaphoreCreateInfo semInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore sem;
        PL_VK(vkCreateSemaphore(ctx.device, &semInfo, nullptr, &sem));
        s.renderFinished.push_back(sem);
    }
    return s;
}

void destroySwapchain(Context& ctx, Swapchain& s) {
    for (VkImageView v : s.views)
        vkDestroyImageView(ctx.device, v, nullptr);
    for (VkSemaphore sem : s.renderFinished)
        vkDestroySemaphore(ctx.device, sem, nullptr);
    if (s.swapchain) vkDestroySwapchainKHR(ctx.device, s.swapchain, nullptr);
    s = Swapchain{};
}

} // namespace pl
