// phonglab view: the desktop viewer. The same renderer as `phonglab render` draws into the same offscreen
// targets, which are then blitted to the swapchain image; Dear ImGui draws the overlay and the light markers
// on top. Flow per frame (frame.cpp): wait for the frame slot, acquire, update uniforms, record (scene, blit,
// overlay), submit, present.
#include "viewer/state.h"
#include "viewer/glfw_library.h"
#include "core/error.h"
#include "core/exposure.h"
#include "core/untrusted_text.h"
#include "scene/load_scene.h"
#include "scene/scene_defaults.h"

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace pl {
namespace view {
namespace {

double startExposure(Viewer& v, FrameSettings settings) {
    if (!v.options.exposure.automatic) return v.options.exposure.ev;
    VkExtent2D size = framebufferExtent(v.window);
    settings.width = std::max(1u, size.width);
    settings.height = std::max(1u, size.height);
    GpuFrame frame = renderFrame(v.renderer, v.scene, settings);
    double ev = std::log2(exposureScale(v.options.exposure, frame.color, frame.ids));
    std::fprintf(stderr, "phonglab: view: --exposure auto: %+.2f EV\n", ev);
    return ev;
}

void destroyViewer(Viewer& v) {
    if (v.ctx.device) vkDeviceWaitIdle(v.ctx.device);
    if (v.imguiReady) {
        ImGui_ImplVulkan_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    if (v.ctx.device) {
        for (FrameSlot& s : v.slots) {
            for (RenderTargets& t : s.targets)
                destroyTargets(v.ctx, t);
            destroyCommandSlot(v.ctx, s.commands);
            if (s.imageAvailable) vkDestroySemaphore(v.ctx.device, s.imageAvailable, nullptr);
            destroyGpuTimer(v.ctx, s.timer);
        }
        if (v.imguiPool) vkDestroyDescriptorPool(v.ctx.device, v.imguiPool, nullptr);
        for (VkFramebuffer fb : v.framebuffers)
            vkDestroyFramebuffer(v.ctx.device, fb, nullptr);
        if (v.overlayPass) vkDestroyRenderPass(v.ctx.device, v.overlayPass, nullptr);
        destroyLabRenderer(v.lab);
        destroyRenderer(v.renderer);
        destroySwapchain(v.ctx, v.swapchain);
    }
    if (v.surface) vkDestroySurfaceKHR(v.ctx.instance, v.surface, nullptr);
    destroyContext(v.ctx);
    if (v.window) glfwDestroyWindow(v.window);
    glfwTerminate();
}

// Mid-run timings, for --frames' summary on stderr (docs/viewer.md, "Frame pacing").
struct FrameTimes {
    std::vector<double> cpu, gpu;
    std::vector<Viewer::Breakdown> breakdowns;
    int frames = 0;
    double seconds = 0;
};

// F's first press makes a new effect set (the selected spot on or off): its modules are specialized on a
// thread of their own while the window opens, and handed to the renderer's library at the press (and kept
// in the folder for the next run), so that the press pays for the driver's pipeline alone
// (docs/specialization.md, "Ahead of the frame").
void specializeToggleAhead(Viewer& v, FrameSettings settings) {
    if (v.scene.lights.empty() || !v.options.labShaderDir.empty()) return;
    const Light kept = v.scene.lights[v.selected];
    toggleSpot(v.scene.lights[v.selected]);
    settings.display = true;
    const PipelineKey key = pipelineKey(settings, effectsOf(v.renderer, v.scene), v.variant.interp);
    v.scene.lights[v.selected] = kept;
    v.specializingAhead = std::async(std::launch::async, [key] {
        try {
            return prespecializeModules("", key); // the renderer's cache is the default one
        } catch (...) {
            return SpecializedSpirvCache{}; // F specializes what it needs itself
        }
    });
}

void openWindow(Viewer& v, const ViewerOptions& options) {
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    std::string title = "phonglab - " + std::filesystem::path(options.scenePath).filename().string();
    v.window = glfwCreateWindow(int(options.width), int(options.height), title.c_str(), nullptr, nullptr);
    if (!v.window) throw Error("view: the window could not be created");
    glfwSetWindowUserPointer(v.window, &v);
    glfwSetKeyCallback(v.window, onKey);
    glfwSetFramebufferSizeCallback(v.window, onResize);
    glfwSetScrollCallback(v.window, onScroll);
    glfwSetMouseButtonCallback(v.window, onMouseButton);
    glfwSetCursorPosCallback(v.window, onCursor);
}

// The device for the window's surface, the renderer with its first pipeline, the lab shaders' renderer.
void createDevice(Viewer& v, const ViewerOptions& options) {
    ContextOptions co = options.context;
    uint32_t count = 0;
    const char** extensions = glfwGetRequiredInstanceExtensions(&count);
    co.instanceExtensions.assign(extensions, extensions + count);
    co.presentation = true;
    createContext(v.ctx, co);
    PL_VK(glfwCreateWindowSurface(v.ctx.instance, v.window, nullptr, &v.surface));
    RendererOptions ro;
    ro.framesInFlight = kFramesInFlight;
    ro.lightLists = options.lightLists;
    ro.mergeDraws = options.mergeDraws;
    ro.noperspective = options.noperspective;
    createRenderer(v.renderer, v.ctx, v.scene, ro);
    FrameSettings first;
    first.variant = v.variant;
    first.uber = options.uber;
    // Only auto exposure draws a frame read back (with ids, which a device without geometryShader lacks): its
    // renderFrame builds that pipeline, and the window's frames build their own display pipelines.
    specializeToggleAhead(v, first);
    v.exposureEv = startExposure(v, first);
    if (!options.labShaderDir.empty()) {
        createLabRenderer(v.lab, v.ctx, v.scene, kDisplayFormat, kFramesInFlight);
        if (!loadLabShaders(v)) throw Error(options.labShaderDir + ": the lab shaders do not build");
    }
}

void createFrameSlots(Viewer& v) {
    for (FrameSlot& s : v.slots) {
        s.commands = createCommandSlot(v.ctx, true); // signaled: the first frame's wait returns at once
        VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        PL_VK(vkCreateSemaphore(v.ctx.device, &sem, nullptr, &s.imageAvailable));
        s.timer = createGpuTimer(v.ctx, 4); // scene pass, blit, overlay
    }
}

// Frames until the window closes or --frames are drawn.
FrameTimes runLoop(Viewer& v, const ViewerOptions& options) {
    FrameTimes times;
    uint32_t slot = 0;
    auto last = std::chrono::steady_clock::now(), start = last;
    while (!glfwWindowShouldClose(v.window)) {
        glfwPollEvents();
        auto now = std::chrono::steady_clock::now();
        double dt = std::min(0.1, std::chrono::duration<double>(now - last).count());
        last = now;
        v.fps = dt > 0 ? 0.9 * v.fps + 0.1 / dt : v.fps;
        applyHeldKeys(v, dt);
        VkExtent2D fb = framebufferExtent(v.window);
        if (fb.width == 0 || fb.height == 0) { // minimized: wait, render nothing
            glfwWaitEventsTimeout(0.05);
            continue;
        }
        if (v.framebufferResized && !recreateSwapchain(v)) continue;
        bool lastFrame = options.frames > 0 && times.frames + 1 >= options.frames;
        if (!(options.presentFloor ? drawFloorFrame(v, slot) : drawFrame(v, slot, lastFrame))) continue;
        times.cpu.push_back(v.cpuMs);
        times.breakdowns.push_back(v.times);
        if (times.frames >= int(kFramesInFlight)) times.gpu.push_back(v.gpuMs); // the slot's previous frame
        slot = (slot + 1) % kFramesInFlight;
        if (++times.frames >= options.frames && options.frames > 0) break;
    }
    times.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return times;
}

double median(std::vector<double> x) {
    if (x.empty()) return 0.0;
    std::nth_element(x.begin(), x.begin() + long(x.size() / 2), x.end());
    return x[x.size() / 2];
}

void printFrameTimes(const Viewer& v, const FrameTimes& t) {
    // The present floor writes no timestamps (drawFloorFrame): it has CPU and frame times alone.
    const bool floor = v.options.presentFloor;
    char gpu[32] = "";
    if (!floor) std::snprintf(gpu, sizeof gpu, ", GPU %.2f ms", median(t.gpu));
    std::fprintf(
        stderr,
        "phonglab: view%s: %d frames at %ux%u in %.2f s: %.1f fps; CPU %.2f ms%s (medians); %zu draw "
        "calls a scene pass for the file's %zu draws\n",
        floor ? " (present floor: the scene pass alone)" : "", t.frames, v.swapchain.extent.width,
        v.swapchain.extent.height, t.seconds, t.frames / t.seconds, median(t.cpu), gpu, drawCallsPerPass(v),
        v.scene.draws.size());
    auto part = [&](double Viewer::Breakdown::*field) {
        std::vector<double> x;
        for (size_t i = kFramesInFlight; i < t.breakdowns.size(); ++i)
            x.push_back(t.breakdowns[i].*field);
        return median(x);
    };
    char gpuParts[96] = "";
    if (!floor)
        std::snprintf(gpuParts, sizeof gpuParts, "GPU scene %.2f, blit %.2f, overlay %.2f ms; ",
                      part(&Viewer::Breakdown::scene), part(&Viewer::Breakdown::blit),
                      part(&Viewer::Breakdown::overlay));
    std::fprintf(
        stderr,
        "phonglab: view: per frame (medians): %sCPU wait %.2f, acquire %.2f, record and submit %.2f, "
        "present %.2f ms; frame %.2f ms\n",
        gpuParts, part(&Viewer::Breakdown::wait), part(&Viewer::Breakdown::acquire), median(t.cpu),
        part(&Viewer::Breakdown::present), part(&Viewer::Breakdown::frame));
}

} // namespace
} // namespace view

int runViewer(const ViewerOptions& options) {
    using namespace view;
    Viewer v;
    v.options = options;
    v.scene = loadScene(options.scenePath, options.load);
    for (const std::string& w : v.scene.warnings)
        std::fprintf(stderr, "phonglab: warning: %s\n", printable(w).c_str());
    setCamera(v, v.scene.camera);
    v.bounds = sceneBounds(v.scene);
    for (const Light& l : v.scene.lights)
        v.aims.push_back(Aim::of(l.direction));
    v.variant = options.variant;

    loadGlfw();
    if (!glfwInit()) throw Error("view: no display (GLFW could not initialize; is DISPLAY set?)");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw Error("view: GLFW finds no Vulkan loader");
    }
    try {
        openWindow(v, options);
        createDevice(v, options);
        createFrameSlots(v);
        while (!recreateSwapchain(v))
            glfwWaitEventsTimeout(0.05);
        if (!options.presentFloor) initImgui(v);
        const FrameTimes times = runLoop(v, options);
        if (options.frames > 0 && !times.cpu.empty()) printFrameTimes(v, times);
    } catch (...) {
        destroyViewer(v);
        throw;
    }
    destroyViewer(v);
    checkValidation(v.ctx);
    return 0;
}

} // namespace pl
