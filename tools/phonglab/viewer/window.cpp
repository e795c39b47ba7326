// The window's Vulkan objects: the overlay's render pass and framebuffers, the swapchain when the window
// changes, and Dear ImGui.
#include "viewer/state.h"
#include "core/error.h"
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>
#include <algorithm>

namespace pl::view {
namespace {

void createOverlayPass(Viewer& v) {
    // Dear ImGui 1.86's Vulkan backend needs a render pass: it draws over the scene's frame (load, not
    // clear).
    VkAttachmentDescription color{};
    color.format = v.swapchain.format;
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &ref;
    VkSubpassDependency dep{};
    dep.srcSubpass = VK_SUBPASS_EXTERNAL;
    dep.dstSubpass = 0;
    dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    info.attachmentCount = 1;
    info.pAttachments = &color;
    info.subpassCount = 1;
    info.pSubpasses = &subpass;
    info.dependencyCount = 1;
    info.pDependencies = &dep;
    PL_VK(vkCreateRenderPass(v.ctx.device, &info, nullptr, &v.overlayPass));
}

void createFramebuffers(Viewer& v) {
    for (VkImageView view : v.swapchain.views) {
        VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        info.renderPass = v.overlayPass;
        info.attachmentCount = 1;
        info.pAttachments = &view;
        info.width = v.swapchain.extent.width;
        info.height = v.swapchain.extent.height;
        info.layers = 1;
        VkFramebuffer fb;
        PL_VK(vkCreateFramebuffer(v.ctx.device, &info, nullptr, &fb));
        v.framebuffers.push_back(fb);
    }
}

} // namespace

VkExtent2D framebufferExtent(GLFWwindow* w) {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(w, &fw, &fh); // pixels, which differ from window coordinates on HiDPI screens
    return {uint32_t(std::max(fw, 0)), uint32_t(std::max(fh, 0))};
}

// Returns false while the window has no area (minimized): nothing to render into.
bool recreateSwapchain(Viewer& v) {
    VkExtent2D extent = framebufferExtent(v.window);
    if (extent.width == 0 || extent.height == 0) return false;
    vkDeviceWaitIdle(v.ctx.device);
    for (VkFramebuffer fb : v.framebuffers)
        vkDestroyFramebuffer(v.ctx.device, fb, nullptr);
    v.framebuffers.clear();
    Swapchain old = v.swapchain;
    v.swapchain = createSwapchain(v.ctx, v.surface, extent, v.options.vsync, old.swapchain);
    destroySwapchain(v.ctx, old);
    if (!v.overlayPass) createOverlayPass(v);
    createFramebuffers(v);
    if (v.imguiReady) ImGui_ImplVulkan_SetMinImageCount(uint32_t(v.swapchain.images.size()));
    v.framebufferResized = false;
    v.overlayDirty = true;
    return true;
}

void initImgui(Viewer& v) {
    VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    poolInfo.maxSets = 16;
    poolInfo.poolSizeCount = 1;
    poolInfo.pPoolSizes = sizes;
    PL_VK(vkCreateDescriptorPool(v.ctx.device, &poolInfo, nullptr, &v.imguiPool));
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr; // no imgui.ini next to the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(v.window, true); // chains to the callbacks installed before it
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = v.ctx.instance;
    info.PhysicalDevice = v.ctx.physicalDevice;
    info.Device = v.ctx.device;
    info.QueueFamily = v.ctx.queueFamily;
    info.Queue = v.ctx.queue;
    info.PipelineCache = v.renderer.library->pipelineCache;
    info.DescriptorPool = v.imguiPool;
    info.MinImageCount = uint32_t(v.swapchain.images.size());
    info.ImageCount = uint32_t(v.swapchain.images.size());
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    ImGui_ImplVulkan_Init(&info, v.overlayPass);
    submitOnce(v.ctx, [](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    v.imguiReady = true;
}

} // namespace pl::view
