// One frame: plan (uniforms, pipelines), record (the scene pass, the blit, the overlay), submit, present,
// and what the previous frame of the slot left to read (timestamps, screenshots, non-finite fragments).
#include "viewer/state.h"
#include "core/error.h"
#include "core/image.h"
#include "core/untrusted_text.h"
#include <imgui.h>
#include <imgui_impl_vulkan.h>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <utility>

namespace pl::view {
namespace {

void ensureTargets(Viewer& v, FrameSlot& slot, uint32_t panels, VkExtent2D panel) {
    for (uint32_t i = 0; i < panels; ++i)
        if (slot.extents[i].width != panel.width || slot.extents[i].height != panel.height) {
            destroyTargets(v.ctx, slot.targets[i]);
            FrameSettings display;
            display.width = panel.width;
            display.height = panel.height;
            display.display = true; // RGBA8, no ids: what the window shows, at a third of the bandwidth
            slot.targets[i] = createTargets(v.ctx, display);
            slot.extents[i] = panel;
        }
}

// What a frame draws: one panel, or the three interpolations side by side, with the pipelines and uniforms
// for the state the keys left.
struct FramePlan {
    uint32_t panels = 1;
    VkExtent2D panel{};
    FrameSettings settings;
    std::array<VkPipeline, 3> pipelines{};
    bool lab = false; // the lab shaders draw it (--lab-shaders)
    // One panel of phonglab's shaders: the scene pass draws straight into the swapchain image, with pipelines
    // made for its format, and no blit (2.3-2.8 ms of lab08's frame at 1280x720 on lavapipe).
    bool direct = false;
};

// What a frame copies back for the host: the whole image for a screenshot (which serves a pin too), or the
// pinned texel alone for the pin's refresh, ten times a second while a pixel is pinned.
struct Readback {
    bool image = false, texel = false;
    uint32_t x = 0, y = 0; // the texel
    bool any() const { return image || texel; }
};

void recordPanelReadback(VkCommandBuffer cmd, const RenderTargets& t, const Readback& readback) {
    if (readback.image)
        recordReadback(cmd, t, false);
    else if (readback.texel)
        recordTexelReadback(cmd, t, readback.x, readback.y);
}

// The panels' RGBA8 bytes, or BGRA8 where the one panel was read from a B8G8R8A8 swapchain image.
void writeScreenshot(Viewer& v, FrameSlot& slot, const FramePlan& plan) {
    const uint32_t panels = plan.panels;
    const VkExtent2D panel = plan.panel;
    const bool bgra = plan.direct && v.swapchain.format == VK_FORMAT_B8G8R8A8_UNORM;
    Image image(panel.width * panels, panel.height);
    for (uint32_t p = 0; p < panels; ++p) {
        const uint8_t* pixels = static_cast<const uint8_t*>(slot.targets[p].readback.mapped);
        for (uint32_t y = 0; y < panel.height; ++y)
            for (uint32_t x = 0; x < panel.width; ++x)
                for (int k = 0; k < 3; ++k)
                    image.at(p * panel.width + x, y)[k] =
                        pixels[(size_t(y) * panel.width + x) * 4 + size_t(bgra ? 2 - k : k)] / 255.0f;
    }
    std::string path = v.screenshotPath;
    if (path.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "phonglab-%04d.png", v.screenshotCounter++);
        path = (std::filesystem::path(v.options.screenshotDir) / name).string();
    }
    if (!v.screenshotPath.empty()) {
        writePng(path, image); // --screenshot F.png: the run's output, whose failure is the run's
    } else {
        try {
            writePng(path, image);
        } catch (const Error& e) {
            warn(std::string(e.what()) + "; F12's screenshot is not written"); // the viewer goes on
            return;
        }
    }
    std::printf("%s\n", printable(path).c_str());
    std::fflush(stdout);
}

// The last check on every frame (docs/lighting.md): the GPU counts fragments with a NaN or infinite color,
// and the viewer warns, on stderr once per run of bad frames and in the overlay while they last.
void reportNonFinite(Viewer& v, uint32_t slotIndex) {
    if (!v.slots[slotIndex].timerWritten) return; // the slot has not drawn yet
    uint32_t count = nonFiniteFragments(v.renderer, slotIndex);
    if (count && !v.nonFiniteFragments)
        std::fprintf(stderr, "phonglab: view: warning: %u fragments of a frame had a NaN or infinite color\n",
                     count);
    v.nonFiniteFragments = count;
}

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// The slot's previous frame is done: its NaN count and its timestamps (scene pass, blit, overlay).
void readPreviousFrame(Viewer& v, FrameSlot& slot, uint32_t slotIndex) {
    reportNonFinite(v, slotIndex);
    if (!slot.timerWritten) return;
    std::vector<double> ms;
    if (!readGpuTimer(v.ctx, slot.timer, false, ms)) return;
    v.gpuMs = v.times.scene = ms[0];
    v.times.blit = ms[1];
    v.times.overlay = ms[2];
}

// For a variant that fails to build from the files on disk after F5: a pipeline already made for the same
// targets (the last good shaders), else the built-in shaders' (embedded SPIR-V), kept until F5 succeeds.
VkPipeline fallbackPipeline(Renderer& r, const Renderer::PipelineKey& key) {
    for (const auto& [k, pipeline] : r.library->pipelines)
        if (k.display == key.display && k.displayFormat == key.displayFormat && k.samples == key.samples &&
            k.blend == key.blend)
            return pipeline;
    const std::string shaderDir = std::exchange(r.library->shaderDir, std::string());
    VkPipeline builtIn = pipelineFor(r, key);
    r.library->shaderDir = shaderDir;
    return builtIn;
}

FramePlan planFrame(Viewer& v, FrameSlot& slot, uint32_t slotIndex, bool screenshot) {
    FramePlan plan;
    const VkExtent2D full = v.swapchain.extent;
    plan.lab = !v.options.labShaderDir.empty();
    plan.panels = v.compare && !plan.lab ? 3 : 1;
    // The swapchain's own format, when it is one the blit would only reorder (not an sRGB one), and a
    // screenshot read from the image itself.
    const VkFormat format = v.swapchain.format;
    plan.direct = !plan.lab && plan.panels == 1 && (!screenshot || v.swapchain.readable) &&
                  (format == VK_FORMAT_B8G8R8A8_UNORM || format == VK_FORMAT_R8G8B8A8_UNORM);
    plan.panel = {std::max(1u, full.width / plan.panels), full.height};
    ensureTargets(v, slot, plan.panels, plan.panel);
    FrameSettings& settings = plan.settings;
    settings.width = plan.panel.width;
    settings.height = plan.panel.height;
    settings.variant = v.variant;
    settings.uber = v.options.uber;
    settings.display = true;
    settings.displayScale = std::exp2(v.exposureEv);
    if (plan.lab) {
        // The student's uniforms from the same state the keys drive: the selected light, the camera.
        Light light = v.scene.lights.empty() ? Light{} : v.scene.lights[v.selected];
        updateLabUniforms(
            v.lab,
            labFrameState(v.scene, v.camera, light, double(plan.panel.width) / double(plan.panel.height)),
            slotIndex);
        return plan;
    }
    // The scene's effects now, so that F (spot on or off) gets its specialized pipeline this very frame.
    Effects effects = effectsOf(v.renderer, v.scene);
    updateUniforms(v.renderer, v.scene, effects, v.camera, settings, slotIndex);
    const Interp order[3] = {Interp::Flat, Interp::Smooth, Interp::NoPerspective};
    for (uint32_t p = 0; p < plan.panels; ++p) {
        Renderer::PipelineKey key = pipelineKey(settings, effects, v.compare ? order[p] : v.variant.interp);
        if (plan.direct) key.displayFormat = v.swapchain.format;
        try {
            plan.pipelines[p] = pipelineFor(v.renderer, key);
        } catch (const Error& e) { // a variant first built from a broken file after F5: keep what works
            v.shaderError = e.what();
            plan.pipelines[p] = fallbackPipeline(v.renderer, key);
        }
    }
    return plan;
}

// The panels' targets to the swapchain image: a blit converts the format and does not filter at 1:1. The
// image is left ready for the overlay.
void blitPanels(Viewer& v, FrameSlot& slot, const FramePlan& plan, VkImage target, const Readback& readback) {
    VkCommandBuffer cmd = slot.commands.cmd;
    imageBarrier(cmd, {.image = target,
                       .from = VK_IMAGE_LAYOUT_UNDEFINED,
                       .to = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                       .before = {VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0},
                       .after = {VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT}});
    const VkExtent2D panel = plan.panel;
    if (plan.panels * panel.width < v.swapchain.extent.width) {
        // Compare mode's panels leave the odd column or two at the right: cleared, then blitted over (a
        // clear of the whole image costs lavapipe about a millisecond at 1280x720, so only then).
        VkClearColorValue black{};
        VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &black, 1, &all);
        memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    }
    for (uint32_t p = 0; p < plan.panels; ++p) {
        VkImageBlit blit{};
        blit.srcSubresource = blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[1] = {int32_t(panel.width), int32_t(panel.height), 1};
        blit.dstOffsets[0] = {int32_t(p * panel.width), 0, 0};
        blit.dstOffsets[1] = {int32_t((p + 1) * panel.width), int32_t(panel.height), 1};
        vkCmdBlitImage(cmd, slot.targets[p].color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
        if (p == 0 || readback.image) recordPanelReadback(cmd, slot.targets[p], readback);
    }
    imageBarrier(cmd,
                 {.image = target,
                  .from = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  .to = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  .before = {VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT},
                  .after = {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                            VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT}});
}

// The scene pass straight into the swapchain image (FramePlan::direct), with the slot's depth target; the
// image is left ready for the overlay.
void drawOnSwapchain(Viewer& v, FrameSlot& slot, uint32_t slotIndex, const FramePlan& plan,
                     uint32_t imageIndex, const Readback& readback) {
    RenderTargets onSwapchain = slot.targets[0];
    onSwapchain.color.image = v.swapchain.images[imageIndex];
    onSwapchain.color.view = v.swapchain.views[imageIndex];
    onSwapchain.color.format = v.swapchain.format;
    // Without a readback the image stays a color attachment; the overlay pass's own dependency orders its
    // drawing after the scene's. A readback copies the scene out first, as the panels' targets are.
    onSwapchain.onSwapchain = !readback.any();
    VkCommandBuffer cmd = slot.commands.cmd;
    recordScene(v.renderer, cmd, onSwapchain, plan.settings, plan.pipelines[0], slotIndex);
    if (!readback.any()) return;
    recordPanelReadback(cmd, onSwapchain, readback);
    imageBarrier(cmd,
                 {.image = onSwapchain.color.image,
                  .from = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  .to = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  .before = {VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0},
                  .after = {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                            VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT}});
}

// The scene into the panels' own targets (not drawn on the swapchain image): the lab shaders' one panel, or
// phonglab's one or three.
void recordPanels(Viewer& v, FrameSlot& slot, uint32_t slotIndex, const FramePlan& plan) {
    VkCommandBuffer cmd = slot.commands.cmd;
    if (plan.lab) {
        recordLabScene(v.lab, cmd, slot.targets[0], plan.settings.background, slotIndex);
        return;
    }
    for (uint32_t p = 0; p < plan.panels; ++p)
        recordScene(v.renderer, cmd, slot.targets[p], plan.settings, plan.pipelines[p], slotIndex);
}

// The frame's commands: the scene pass per panel, the blits to the swapchain image (or the one panel drawn
// on it), the overlay on top, with a timestamp after each; and the panels read back for a screenshot.
void recordFrame(Viewer& v, FrameSlot& slot, uint32_t slotIndex, const FramePlan& plan, uint32_t imageIndex,
                 const Readback& readback) {
    VkCommandBuffer cmd = slot.commands.cmd;
    beginCommands(slot.commands);
    resetGpuTimer(cmd, slot.timer);
    markGpuTime(cmd, slot.timer, 0, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT);
    if (plan.direct) {
        drawOnSwapchain(v, slot, slotIndex, plan, imageIndex, readback);
        markGpuTime(cmd, slot.timer, 1, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT);
    } else {
        recordPanels(v, slot, slotIndex, plan);
        markGpuTime(cmd, slot.timer, 1, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT);
        blitPanels(v, slot, plan, v.swapchain.images[imageIndex], readback);
    }
    markGpuTime(cmd, slot.timer, 2, VK_PIPELINE_STAGE_2_TRANSFER_BIT);
    VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass.renderPass = v.overlayPass;
    pass.framebuffer = v.framebuffers[imageIndex];
    pass.renderArea = v.overlayArea; // what ImGui draws on (overlay.cpp), the rest as the scene left it
    vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);
    markGpuTime(cmd, slot.timer, 3, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT);
    PL_VK(vkEndCommandBuffer(cmd));
}

// Submits the frame after the image is acquired, and presents it once the frame is done.
VkResult submitAndPresent(Viewer& v, FrameSlot& slot, uint32_t imageIndex) {
    VkSemaphore finished = v.swapchain.renderFinished[imageIndex];
    // The image's first use: a transfer (a blit or a clear) or, drawn directly, the scene pass's layout
    // transition and its color writes.
    VkPipelineStageFlags waitStage =
        VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &slot.imageAvailable;
    submit.pWaitDstStageMask = &waitStage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &slot.commands.cmd;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &finished;
    PL_VK(vkQueueSubmit(v.ctx.queue, 1, &submit, slot.commands.fence));
    slot.timerWritten = true;

    VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    present.waitSemaphoreCount = 1;
    present.pWaitSemaphores = &finished;
    present.swapchainCount = 1;
    present.pSwapchains = &v.swapchain.swapchain;
    present.pImageIndices = &imageIndex;
    auto presentStart = Clock::now();
    VkResult presented = vkQueuePresentKHR(v.ctx.queue, &present);
    v.times.present = msSince(presentStart);
    return presented;
}

// The start of every frame: the interval since the last one, the wait for the slot's previous frame, and an
// image acquired; false when the swapchain had to be recreated first.
bool beginFrame(Viewer& v, FrameSlot& slot, uint32_t& imageIndex) {
    auto waitStart = Clock::now();
    v.times.frame = std::chrono::duration<double, std::milli>(waitStart - v.frameStart).count();
    v.frameStart = waitStart;
    PL_VK(vkWaitForFences(v.ctx.device, 1, &slot.commands.fence, VK_TRUE, UINT64_MAX));
    v.times.wait = msSince(waitStart);
    auto acquireStart = Clock::now();
    VkResult acquired = vkAcquireNextImageKHR(v.ctx.device, v.swapchain.swapchain, UINT64_MAX,
                                              slot.imageAvailable, VK_NULL_HANDLE, &imageIndex);
    v.times.acquire = msSince(acquireStart);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) return recreateSwapchain(v), false;
    if (acquired != VK_SUBOPTIMAL_KHR) vkCheck(acquired, "vkAcquireNextImageKHR");
    PL_VK(vkResetFences(v.ctx.device, 1, &slot.commands.fence));
    return true;
}

void recreateIfPresentAsked(Viewer& v, VkResult presented) {
    if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR || v.framebufferResized)
        recreateSwapchain(v);
    else
        vkCheck(presented, "vkQueuePresentKHR");
}

} // namespace

// One frame in the slot: wait for its previous frame, acquire, plan, record, submit, present. False when the
// swapchain had to be recreated first and nothing was drawn.
bool drawFrame(Viewer& v, uint32_t slotIndex, bool lastFrame) {
    FrameSlot& slot = v.slots[slotIndex];
    uint32_t imageIndex = 0;
    if (!beginFrame(v, slot, imageIndex)) return false;
    auto cpuStart = Clock::now();
    readPreviousFrame(v, slot, slotIndex);

    const bool screenshot = v.screenshotRequested || (lastFrame && !v.options.screenshot.empty());
    updatePin(v); // may ask this frame for the pinned pixel's value
    Readback readback;
    readback.image = screenshot;
    readback.texel =
        v.pin.readRequested && v.pin.x < v.swapchain.extent.width && v.pin.y < v.swapchain.extent.height;
    readback.x = v.pin.x, readback.y = v.pin.y;
    const FramePlan plan = planFrame(v, slot, slotIndex, readback.any());
    drawOverlay(v);
    if (lastFrame && !v.options.screenshot.empty()) v.screenshotPath = v.options.screenshot;
    recordFrame(v, slot, slotIndex, plan, imageIndex, readback);
    VkResult presented = submitAndPresent(v, slot, imageIndex);
    v.cpuMs = msSince(cpuStart) - v.times.present; // recording and submitting, not the present call

    if (readback.any()) PL_VK(vkWaitForFences(v.ctx.device, 1, &slot.commands.fence, VK_TRUE, UINT64_MAX));
    if (screenshot) {
        writeScreenshot(v, slot, plan);
        v.screenshotRequested = false;
        v.screenshotPath.clear();
    }
    if (readback.texel) {
        const uint8_t* mapped = static_cast<const uint8_t*>(slot.targets[0].readback.mapped);
        readPinnedPixel(
            v, readback.image ? mapped + (size_t(readback.y) * plan.panel.width + readback.x) * 4 : mapped,
            plan.direct && v.swapchain.format == VK_FORMAT_B8G8R8A8_UNORM);
    } else if (v.pin.readRequested) {
        v.pin.readRequested = false; // the window shrank past the pin: updatePin unpins it next
    }
    recreateIfPresentAsked(v, presented);
    return true;
}

// The floor the viewer's frame is measured against (`view --present-floor`; docs/viewer.md, "The present
// floor"): the same plan and scene pass as drawFrame's, presented with nothing else: no overlay, no
// timestamps, no pinned pixel, no screenshot.
bool drawFloorFrame(Viewer& v, uint32_t slotIndex) {
    FrameSlot& slot = v.slots[slotIndex];
    uint32_t imageIndex = 0;
    if (!beginFrame(v, slot, imageIndex)) return false;
    auto cpuStart = Clock::now();
    const FramePlan plan = planFrame(v, slot, slotIndex, false);
    VkCommandBuffer cmd = slot.commands.cmd;
    beginCommands(slot.commands);
    if (plan.direct) {
        drawOnSwapchain(v, slot, slotIndex, plan, imageIndex, Readback{});
    } else {
        recordPanels(v, slot, slotIndex, plan);
        blitPanels(v, slot, plan, v.swapchain.images[imageIndex], Readback{});
    }
    imageBarrier(cmd, {.image = v.swapchain.images[imageIndex],
                       .from = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                       .to = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                       .before = {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT},
                       .after = {VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT, 0}});
    PL_VK(vkEndCommandBuffer(cmd));
    VkResult presented = submitAndPresent(v, slot, imageIndex);
    v.cpuMs = msSince(cpuStart) - v.times.present;
    recreateIfPresentAsked(v, presented);
    return true;
}

// --exposure auto takes its scale from one float frame at the window's size, by the rule `render` uses, and
// then holds it as a number of stops that [ and ] step, so the picture does not pump as the view changes.

} // namespace pl::view
