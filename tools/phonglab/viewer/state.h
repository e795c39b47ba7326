#pragma once
// The viewer's state, shared by its stages (docs/viewer.md): input.cpp (keys and mouse), window.cpp (the
// window's Vulkan objects), overlay.cpp, frame.cpp (one frame) and viewer.cpp (start, loop, end).
#include "viewer/viewer.h"

#include "reference/pixel_report.h"
#include "lab/lab_reference.h"
#include "lab/lab_renderer.h"
#include "render/renderer.h"
#include "vulkan/gpu_timer.h"
#include "scene/scene_defaults.h"
#include "vulkan/vk_swapchain.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <glm/glm.hpp>

#include <array>
#include <future>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace pl::view {

constexpr uint32_t kFramesInFlight = 2;

struct FrameSlot {
    CommandSlot commands; // its fence: the frame's submission is done
    VkSemaphore imageAvailable = VK_NULL_HANDLE;
    GpuTimer timer;
    bool timerWritten = false;
    std::array<RenderTargets, 3> targets; // one, or three panels in comparison mode
    std::array<VkExtent2D, 3> extents{};
};

// Spot direction as angles, so that the arrows rotate it predictably (up/down: pitch, left/right: yaw).
struct Aim {
    double yaw = 0, pitch = -1.5707963267948966; // straight down
    static Aim of(const glm::dvec3& d) {
        return {std::atan2(d.x, -d.z), std::asin(std::clamp(d.y, -1.0, 1.0))};
    }
    glm::dvec3 direction() const {
        return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
    }
};

// With --lab-shaders, a pinned pixel is explained by the lab's formula (lab_reference.h), in the reading of
// the lab text nearest to what the window shows there.
struct LabPin {
    bool rgb = false; // the solution declares the bonus's constants: the full RGB model
    std::vector<LabInterpretation> readings;
    std::vector<LabPixelTerms> terms; // per reading
};

struct Viewer {
    ViewerOptions options;
    // F's effect set, specialized while the window opens (specializeToggleAhead).
    std::future<SpecializedSpirvCache> specializingAhead;
    Scene scene;
    Camera camera;
    double cameraYaw = 0, cameraPitch = 0;
    SceneBounds bounds;    // what Home frames and the orbit turns around
    bool orbiting = false; // the left button is held: the camera turns around bounds.center
    double orbitDistance = 0;
    double exposureEv = 0;           // [ and ] step it by half a stop
    uint32_t nonFiniteFragments = 0; // in the last frame read back (reportNonFinite)
    std::vector<Aim> aims;
    size_t selected = 0;
    ShadingVariant variant;
    bool compare = false, overlay = true;
    bool fullOverlay = false; // O: the full panel; else the compact one (overlay.cpp)
    // The overlay's ImGui frame is built again only where it may have changed (drawOverlay): after input,
    // while a held key moves something, and every kOverlayRefresh for its figures; between, the last is drawn
    // again.
    bool overlayDirty = true;
    std::chrono::steady_clock::time_point overlayBuilt;
    VkRect2D overlayArea{}; // what the built frame draws on, the overlay pass's render area (overlay.cpp)
    std::string shaderError;
    int screenshotCounter = 0;
    bool screenshotRequested = false;
    std::string screenshotPath;

    GLFWwindow* window = nullptr;
    Context ctx;
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    Swapchain swapchain;
    Renderer renderer;
    LabRenderer lab;                      // --lab-shaders: draws the scene in place of renderer's pipelines
    std::vector<std::string> labUnfilled; // its uniforms that no quantity fills, listed in the overlay
    std::array<FrameSlot, kFramesInFlight> slots;
    VkRenderPass overlayPass = VK_NULL_HANDLE;
    std::vector<VkFramebuffer> framebuffers;
    VkDescriptorPool imguiPool = VK_NULL_HANDLE;
    bool imguiReady = false;
    bool framebufferResized = false;
    double cpuMs = 0, gpuMs = 0, fps = 0;
    // Where a frame's time goes (docs/viewer.md, "Frame pacing"): on the device, the scene pass, the blit to
    // the swapchain image and the overlay pass (timestamps of the slot's previous frame); on the host, the
    // wait for the slot's fence, the acquire, recording and submitting (cpuMs), and the present call.
    struct Breakdown {
        double scene = 0, blit = 0, overlay = 0, wait = 0, acquire = 0, present = 0;
        double frame = 0; // from the start of the previous frame to this one's: what the eye sees
    } times;
    std::chrono::steady_clock::time_point frameStart = std::chrono::steady_clock::now();
    double lastCursorX = 0, lastCursorY = 0;
    double pressX = 0, pressY = 0; // where the left button went down: a click that does not drag pins
    // The pinned pixel (pin.cpp): its terms, taken again as the lights, the camera or the variant change.
    struct Pin {
        bool on = false;
        uint32_t x = 0, y = 0; // in the framebuffer, from the top left
        std::string text;      // the breakdown as the overlay shows it
        std::string why;       // why there is none (compare mode)
        bool announce = false; // print it on stdout once taken (P or a click) and the window's value read
        std::chrono::steady_clock::time_point taken;
        // The terms as last taken (phonglab's formula, or the lab's with --lab-shaders), composed into text
        // with what the window showed there, which the next frame reads back (readPinnedPixel).
        PixelReport report;
        LabPin lab;
        bool readRequested = false;
        std::optional<glm::dvec3> window; // 8 bits a channel, as shown
    } pin;
};

// input.cpp
void setCamera(Viewer& v, const Camera& camera);
bool loadLabShaders(Viewer& v);
// The draw calls one scene pass records: merged by material (docs/architecture.md, "Merged draws"), or the
// lab shaders' one per draw.
inline size_t drawCallsPerPass(const Viewer& v) {
    return v.options.labShaderDir.empty() ? v.renderer.recorded.size() : v.lab.draws.size();
}
void onMouseButton(GLFWwindow* window, int button, int action, int mods);
void onCursor(GLFWwindow* window, double x, double y);
void onScroll(GLFWwindow* window, double xoffset, double yoffset);
void onKey(GLFWwindow* window, int key, int scancode, int action, int mods);
void onResize(GLFWwindow* window, int width, int height);
void applyHeldKeys(Viewer& v, double dt);

// window.cpp
VkExtent2D framebufferExtent(GLFWwindow* window);
bool recreateSwapchain(Viewer& v);
void initImgui(Viewer& v);

// overlay.cpp
void drawOverlay(Viewer& v);

// pin.cpp
void pinUnderCursor(Viewer& v);
void unpin(Viewer& v);
void updatePin(Viewer& v);
void drawPin(Viewer& v);
// After the frame that readRequested read back: the window's value at the pixel, `texel` (RGBA8, or BGRA8
// where `bgra`), and the breakdown composed with it.
void readPinnedPixel(Viewer& v, const uint8_t* texel, bool bgra);

// frame.cpp
bool drawFrame(Viewer& v, uint32_t slotIndex, bool lastFrame);
bool drawFloorFrame(Viewer& v, uint32_t slotIndex); // the scene pass presented, nothing else

} // namespace pl::view
