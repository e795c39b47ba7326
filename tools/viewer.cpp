// phonglab view: the desktop viewer. The same renderer as `phonglab render` draws into the same offscreen
// targets, which are then blitted to the swapchain image; Dear ImGui draws the overlay and the light markers
// on top. Flow per frame: wait for the frame slot, acquire, update uniforms, record (scene, blit, overlay),
// submit, present.
#include "viewer.h"

#include "core/error.h"
#include "core/exposure.h"
#include "core/image.h"
#include "lab/lab_renderer.h"
#include "render/renderer.h"
#include "scene/scene_defaults.h"
#include "core/untrusted_text.h"
#include "vulkan/vk_swapchain.h"
#include "scene/load_scene.h"
#include "core/constants.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

namespace pl {
namespace {

constexpr uint32_t kFramesInFlight = 2;

struct FrameSlot {
    CommandSlot commands; // its fence: the frame's submission is done
    VkSemaphore imageAvailable = VK_NULL_HANDLE;
    VkQueryPool timestamps = VK_NULL_HANDLE;
    bool timestampsWritten = false;
    std::array<RenderTargets, 3> targets; // one, or three panels in comparison mode
    std::array<VkExtent2D, 3> extents{};
};

// Spot direction as angles, so that the arrows rotate it predictably (up/down: pitch, left/right: yaw).
struct Aim {
    double yaw = 0, pitch = -kPi / 2;
    static Aim of(const glm::dvec3& d) {
        return {std::atan2(d.x, -d.z), std::asin(std::clamp(d.y, -1.0, 1.0))};
    }
    glm::dvec3 direction() const {
        return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
    }
};

struct Viewer {
    ViewerOptions options;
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
};

// ---- input
// -------------------------------------------------------------------------------------------------

void toggleSelectedSpot(Viewer& v) {
    if (v.scene.lights.empty()) return;
    Light& l = v.scene.lights[v.selected];
    toggleSpot(l);
    if (l.type != LightType::Directional) l.direction = v.aims[v.selected].direction();
}

// The camera exactly as given (the file's, or the framing camera of Home), with the fly and orbit angles
// taken from it.
void setCamera(Viewer& v, const Camera& camera) {
    v.camera = camera;
    glm::dvec3 forward = -camera.rotation[2];
    v.cameraYaw = std::atan2(-forward.x, -forward.z);
    v.cameraPitch = std::asin(std::clamp(forward.y, -1.0, 1.0));
}

glm::dmat3 cameraRotation(double yaw, double pitch) {
    return glm::dmat3(glm::rotate(glm::dmat4(1.0), yaw, glm::dvec3(0, 1, 0)) *
                      glm::rotate(glm::dmat4(1.0), pitch, glm::dvec3(1, 0, 0)));
}

// The orbit: the camera at orbitDistance from the scene's center, looking at it, with planes that bracket the
// scene from there.
void placeOnOrbit(Viewer& v) {
    v.camera.rotation = cameraRotation(v.cameraYaw, v.cameraPitch);
    v.camera.position = v.bounds.center + v.camera.rotation[2] * v.orbitDistance;
    bracketBounds(v.camera, v.bounds);
}

// Mouse input arrives as events rather than being polled per frame, so that a quick drag counts in full.
void onMouseButton(GLFWwindow* window, int button, int action, int) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    if (action == GLFW_PRESS) glfwGetCursorPos(window, &v->lastCursorX, &v->lastCursorY);
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    bool overOverlay = v->imguiReady && ImGui::GetIO().WantCaptureMouse;
    bool flying = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    if (action == GLFW_PRESS && !overOverlay && !flying) {
        v->orbiting = true;
        v->orbitDistance = glm::length(v->camera.position - v->bounds.center);
    } else if (action == GLFW_RELEASE) {
        v->orbiting = false;
    }
}

void onCursor(GLFWwindow* window, double x, double y) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    bool flying = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    if (flying || v->orbiting) {
        // Mouse look turns the view with the mouse; the orbit drags the scene round (the camera goes the
        // other way), a little faster.
        double turn = v->orbiting ? 0.005 : 0.003;
        v->cameraYaw -= (x - v->lastCursorX) * turn;
        v->cameraPitch = std::clamp(v->cameraPitch - (y - v->lastCursorY) * turn, -1.5, 1.5);
        if (v->orbiting) {
            placeOnOrbit(*v);
        } else {
            v->camera.rotation = cameraRotation(v->cameraYaw, v->cameraPitch);
        }
    }
    v->lastCursorX = x;
    v->lastCursorY = y;
}

void onScroll(GLFWwindow* window, double, double yoffset) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    if (v->imguiReady && ImGui::GetIO().WantCaptureMouse) return;
    // Zoom: toward or away from the scene's center, 10% of the distance per notch, keeping the view
    // direction.
    glm::dvec3 offset = v->camera.position - v->bounds.center;
    double distance = glm::length(offset);
    if (!(distance > 0)) return;
    double zoomed = distance * std::pow(0.9, yoffset);
    v->camera.position = v->bounds.center + offset * (zoomed / distance);
    if (v->camera.znear > 0.5 * zoomed || v->camera.zfar < 2 * zoomed) bracketBounds(v->camera, v->bounds);
}

void setInterp(Viewer& v, Interp interp) {
    v.variant.interp = interp;
    v.compare = false;
}

// The lab solution's shaders, compiled and given to the lab renderer; on any error the pipeline before stays,
// and the errors ("file:line: message") go to the overlay and stderr. False when nothing was kept.
bool loadLabShaders(Viewer& v) {
    LabBindings bindings = v.options.labBindings;
    std::string errors = addFolderLabBindings(bindings, v.options.labShaderDir);
    LabProgram program = compileLabProgram(v.options.labShaderDir);
    errors += program.errors;
    if (errors.empty()) try {
            std::vector<std::string> unfilled = unfilledLabUniforms(program, bindings);
            setLabProgram(v.lab, std::move(program), std::move(bindings));
            if (unfilled != v.labUnfilled && !unfilled.empty()) {
                std::string list;
                for (const std::string& u : unfilled)
                    list += (list.empty() ? "" : ", ") + u;
                warn(v.options.labShaderDir + ": uniforms left at 0: " + list);
            }
            v.labUnfilled = std::move(unfilled);
            v.shaderError.clear();
            return true;
        } catch (const Error& e) {
            errors = std::string(e.what()) + "\n";
        }
    v.shaderError = errors;
    // A student's text: each line escaped and prefixed (untrusted_text.h).
    if (v.lab.pipeline) warn("view: lab shaders failed, keeping the previous pipeline");
    printErrorLines(errors, v.options.labShaderDir); // at the start: the caller's one line follows
    return false;
}

void reloadLabShaders(Viewer& v) {
    if (loadLabShaders(v))
        std::fprintf(stderr, "phonglab: view: lab shaders reloaded from %s\n",
                     v.options.labShaderDir.c_str());
}

void onKey(GLFWwindow* window, int key, int, int action, int) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    if (action != GLFW_PRESS) return; // once per press; held keys are read each frame in applyHeldKeys
    if (v->imguiReady && ImGui::GetIO().WantCaptureKeyboard) return; // typing into the overlay
    switch (key) {
    case GLFW_KEY_ESCAPE:
        glfwSetWindowShouldClose(window, GLFW_TRUE);
        break;
    case GLFW_KEY_F:
        toggleSelectedSpot(*v);
        break;
    case GLFW_KEY_TAB:
        if (!v->scene.lights.empty()) v->selected = (v->selected + 1) % v->scene.lights.size();
        break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_MINUS:
        if (!v->scene.lights.empty()) {
            Light& l = v->scene.lights[v->selected];
            double step = key == GLFW_KEY_EQUAL ? kRadiansPerDegree : -kRadiansPerDegree;
            l.outerCone = std::clamp(l.outerCone + step, 0.5 * kRadiansPerDegree, 90 * kRadiansPerDegree);
            l.innerCone = std::min(l.innerCone, l.outerCone);
        }
        break;
    case GLFW_KEY_1:
        setInterp(*v, Interp::Flat);
        break;
    case GLFW_KEY_2:
        setInterp(*v, Interp::Smooth);
        break;
    case GLFW_KEY_3:
        setInterp(*v, Interp::NoPerspective);
        break;
    case GLFW_KEY_C:
        v->compare = !v->compare;
        break;
    case GLFW_KEY_G:
        v->variant.lighting =
            v->variant.lighting == Lighting::Fragment ? Lighting::Vertex : Lighting::Fragment;
        break;
    case GLFW_KEY_B:
        v->variant.specular = v->variant.specular == Specular::Blinn ? Specular::Phong : Specular::Blinn;
        break;
    case GLFW_KEY_H:
        v->overlay = !v->overlay;
        break;
    case GLFW_KEY_HOME:
        setCamera(*v, framingCamera(v->scene));
        break;
    case GLFW_KEY_END:
        setCamera(*v, v->scene.camera);
        break;
    case GLFW_KEY_LEFT_BRACKET:
    case GLFW_KEY_RIGHT_BRACKET:
        v->exposureEv = std::clamp(v->exposureEv + (key == GLFW_KEY_RIGHT_BRACKET ? 0.5 : -0.5), -20.0, 20.0);
        break;
    case GLFW_KEY_F12:
        v->screenshotRequested = true;
        break;
    case GLFW_KEY_F5: {
        if (!v->options.labShaderDir.empty()) {
            reloadLabShaders(*v);
            break;
        }
        // Recompile every pipeline in use from the GLSL on disk; on any error keep the ones we have. The
        // renderer reads from disk during the attempt, so that shaderKey gives the modules from-disk shaders
        // get.
        const std::string previousDir = std::exchange(v->renderer.library->shaderDir, v->options.shaderDir);
        std::vector<std::pair<Renderer::PipelineKey, VkPipeline>> rebuilt;
        std::string errors;
        for (const auto& [key2, old] : v->renderer.library->pipelines) {
            CompiledShader vs = compileShader(shaderSource(
                v->options.shaderDir, shaderKey(*v->renderer.library, key2, ShaderStage::Vertex)));
            CompiledShader fs = compileShader(shaderSource(
                v->options.shaderDir, shaderKey(*v->renderer.library, key2, ShaderStage::Fragment)));
            errors += vs.errors + fs.errors;
            if (errors.empty())
                rebuilt.push_back({key2, buildPipeline(*v->renderer.library, vs.spirv, fs.spirv, key2)});
        }
        if (!errors.empty()) {
            for (auto& [k, p] : rebuilt)
                vkDestroyPipeline(v->ctx.device, p, nullptr);
            v->renderer.library->shaderDir = previousDir;
            v->shaderError = errors;
            std::fprintf(stderr, "phonglab: view: shader reload failed, keeping the previous pipelines:\n%s",
                         errors.c_str());
            break;
        }
        vkDeviceWaitIdle(v->ctx.device);
        for (auto& [k, p] : rebuilt) {
            vkDestroyPipeline(v->ctx.device, v->renderer.library->pipelines[k], nullptr);
            v->renderer.library->pipelines[k] = p;
        }
        // v->renderer.library->shaderDir stays: variants built later come from disk too.
        v->shaderError.clear();
        std::fprintf(stderr, "phonglab: view: shaders reloaded from %s\n", v->options.shaderDir.c_str());
        break;
    }
    default:
        break;
    }
}

void onResize(GLFWwindow* window, int, int) {
    static_cast<Viewer*>(glfwGetWindowUserPointer(window))->framebufferResized = true;
}

// Continuous controls, scaled by the frame time so speed does not depend on the frame rate.
void applyHeldKeys(Viewer& v, double dt) {
    GLFWwindow* w = v.window;
    if (v.imguiReady && ImGui::GetIO().WantCaptureKeyboard) return;
    auto held = [&](int key) { return glfwGetKey(w, key) == GLFW_PRESS ? 1.0 : 0.0; };
    bool flying = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    glm::dvec3 move(held(GLFW_KEY_D) - held(GLFW_KEY_A), held(GLFW_KEY_E) - held(GLFW_KEY_Q),
                    held(GLFW_KEY_S) - held(GLFW_KEY_W));
    const double speed = 1.5; // units per second
    if (flying) {
        v.camera.position += v.camera.rotation * move * (speed * dt);
    } else if (!v.scene.lights.empty()) {
        v.scene.lights[v.selected].position += move * (speed * dt);
        const double turn = 60 * kRadiansPerDegree; // per second
        Aim& aim = v.aims[v.selected];
        aim.pitch =
            std::clamp(aim.pitch + (held(GLFW_KEY_UP) - held(GLFW_KEY_DOWN)) * turn * dt, -kPi / 2, kPi / 2);
        aim.yaw += (held(GLFW_KEY_RIGHT) - held(GLFW_KEY_LEFT)) * turn * dt;
        if (v.scene.lights[v.selected].type != LightType::Point)
            v.scene.lights[v.selected].direction = aim.direction();
    }
}

// ---- Vulkan objects of the window
// ---------------------------------------------------------------------------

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

// ---- overlay
// ---------------------------------------------------------------------------------------------------

void drawMarkers(Viewer& v) {
    // Each light as a small unlit marker at its position; a spot's marker shows its direction.
    VkExtent2D e = v.swapchain.extent;
    double aspect = double(e.width) / double(e.height);
    glm::dmat4 vp = viewProjection(v.camera, v.renderer.origin, aspect);
    auto toScreen = [&](glm::dvec3 p, ImVec2& out) {
        glm::dvec4 c = vp * glm::dvec4(p - v.renderer.origin, 1.0);
        if (c.w <= 1e-6) return false;
        out = ImVec2(float((c.x / c.w * 0.5 + 0.5) * e.width), float((0.5 - c.y / c.w * 0.5) * e.height));
        return true;
    };
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    for (size_t i = 0; i < v.scene.lights.size(); ++i) {
        const Light& l = v.scene.lights[i];
        if (l.type == LightType::Directional) continue;
        ImVec2 p, tip;
        if (!toScreen(l.position, p)) continue;
        glm::dvec3 c =
            glm::clamp(l.intensity / std::max({l.intensity.x, l.intensity.y, l.intensity.z, 1e-9}), 0.0, 1.0);
        ImU32 color = IM_COL32(int(c.x * 255), int(c.y * 255), int(c.z * 255), 255);
        draw->AddCircleFilled(p, 5.0f, color);
        if (i == v.selected) draw->AddCircle(p, 9.0f, IM_COL32(255, 255, 255, 255), 0, 1.5f);
        if (l.type == LightType::Spot && toScreen(l.position + l.direction * 0.35, tip))
            draw->AddLine(p, tip, color, 2.0f);
    }
}

const char* typeName(LightType t) {
    return t == LightType::Spot ? "spot" : t == LightType::Point ? "point" : "directional";
}

// Every light by name and type (the first 16), the selected one highlighted; a click selects it, as Tab does.
void drawLightList(Viewer& v) {
    const size_t shown = std::min<size_t>(v.scene.lights.size(), 16);
    for (size_t i = 0; i < shown; ++i) {
        const Light& l = v.scene.lights[i];
        std::string label = std::to_string(i + 1) + ". " + (l.name.empty() ? "(unnamed)" : l.name) + " (" +
                            typeName(l.type) + ")##light" + std::to_string(i);
        if (ImGui::Selectable(label.c_str(), i == v.selected)) v.selected = i;
    }
    if (v.scene.lights.size() > shown)
        ImGui::TextDisabled("... and %zu more (Tab)", v.scene.lights.size() - shown);
}

void drawOverlay(Viewer& v) {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    drawMarkers(v);
    if (v.overlay) {
        ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
        ImGui::SetNextWindowBgAlpha(0.8f);
        ImGui::Begin("phonglab", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::Text("%s", v.ctx.properties.deviceName);
        ImGui::Text("CPU %.2f ms  GPU %.2f ms  %.1f fps", v.cpuMs, v.gpuMs, v.fps);
        ImGui::Text("GPU scene %.2f blit %.2f overlay %.2f | CPU wait %.2f acquire %.2f present %.2f | "
                    "frame %.2f ms",
                    v.times.scene, v.times.blit, v.times.overlay, v.times.wait, v.times.acquire,
                    v.times.present, v.times.frame);
        ImGui::Text("interp %s%s | lighting %s | specular %s | %s pipeline", name(v.variant.interp),
                    v.compare ? " (compare)" : "", name(v.variant.lighting), name(v.variant.specular),
                    v.options.uber ? "uber" : "specialized");
        if (!v.options.labShaderDir.empty()) {
            ImGui::Text("lab shaders: %s (the variant keys and exposure do not apply)",
                        v.options.labShaderDir.c_str());
            if (!v.labUnfilled.empty()) {
                ImGui::TextColored(ImVec4(1, 0.75f, 0.3f, 1),
                                   "uniforms left at 0 (--uniform NAME=QUANTITY):");
                for (const std::string& u : v.labUnfilled)
                    ImGui::BulletText("%s", u.c_str());
            }
        }
        if (v.compare || v.variant.interp == Interp::NoPerspective)
            ImGui::Text("noperspective: %s", v.renderer.library->noperspectiveBySmooth
                                                 ? "carried by smooth (q*w, w): this driver clips it wrongly"
                                                 : "the qualifier itself");
        float ev = float(v.exposureEv);
        if (ImGui::SliderFloat("exposure (EV)", &ev, -10.0f, 10.0f, "%.1f")) v.exposureEv = ev;
        if (!v.scene.lights.empty()) {
            ImGui::Separator();
            if (v.scene.defaultLights)
                ImGui::TextColored(ImVec4(1, 0.8f, 0.4f, 1),
                                   "the file has no lights: phonglab's default key and fill");
            drawLightList(v);
            Light& l = v.scene.lights[v.selected];
            ImGui::Text("light %zu of %zu: %s (%s)", v.selected + 1, v.scene.lights.size(), l.name.c_str(),
                        typeName(l.type));
            glm::vec3 pos(l.position);
            if (ImGui::DragFloat3("position", &pos.x, 0.01f)) l.position = glm::dvec3(pos);
            Aim& aim = v.aims[v.selected];
            float angles[2] = {float(aim.yaw / kRadiansPerDegree), float(aim.pitch / kRadiansPerDegree)};
            if (ImGui::DragFloat2("yaw, pitch", angles, 0.5f)) {
                aim.yaw = angles[0] * kRadiansPerDegree;
                aim.pitch = std::clamp(double(angles[1]), -90.0, 90.0) * kRadiansPerDegree;
                if (l.type != LightType::Point) l.direction = aim.direction();
            }
            glm::dvec3 d = l.direction;
            ImGui::Text("direction %.3f %.3f %.3f", d.x, d.y, d.z);
            float cutoff = float(l.outerCone / kRadiansPerDegree);
            if (ImGui::SliderFloat("cut-off (deg)", &cutoff, 0.5f, 90.0f)) {
                l.outerCone = cutoff * kRadiansPerDegree;
                l.innerCone = std::min(l.innerCone, l.outerCone);
            }
            glm::vec3 intensity(l.intensity);
            if (ImGui::DragFloat3("intensity", &intensity.x, 0.01f, 0.0f, 1e4f))
                l.intensity = glm::max(glm::dvec3(intensity), glm::dvec3(0.0));
        }
        if (!v.scene.draws.empty()) {
            ImGui::Separator();
            uint32_t mi = v.scene.draws[0].material;
            Material& m = v.scene.materials[mi];
            ImGui::Text("material of the first object: %s", m.name.c_str());
            bool changed = false;
            glm::vec3 ke(m.emissive), ka(m.ambient), kd(m.diffuse), ks(m.specular);
            float n = float(m.shininess);
            changed |= ImGui::ColorEdit3("Ke", &ke.x, ImGuiColorEditFlags_Float);
            changed |= ImGui::ColorEdit3("Ka", &ka.x, ImGuiColorEditFlags_Float);
            changed |= ImGui::ColorEdit3("Kd", &kd.x, ImGuiColorEditFlags_Float);
            changed |= ImGui::ColorEdit3("Ks", &ks.x, ImGuiColorEditFlags_Float);
            changed |= ImGui::DragFloat("shininess", &n, 0.5f, 0.0f, 10000.0f);
            if (changed) {
                m.emissive = glm::max(glm::dvec3(ke), 0.0);
                m.ambient = glm::max(glm::dvec3(ka), 0.0);
                m.diffuse = glm::max(glm::dvec3(kd), 0.0);
                m.specular = glm::max(glm::dvec3(ks), 0.0);
                m.shininess = std::max(0.0, double(n));
                updateMaterials(v.renderer, v.scene);
            }
        }
        if (v.nonFiniteFragments)
            ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "%u fragments with a NaN or infinite color",
                               v.nonFiniteFragments);
        if (!v.shaderError.empty()) {
            ImGui::Separator();
            ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "shader error (previous pipelines kept):");
            ImGui::TextWrapped("%s", v.shaderError.c_str());
        }
        ImGui::Separator();
        ImGui::TextDisabled("F spot  arrows aim  =/- cut-off  Tab light  WASDQE move (RMB: fly)\n"
                            "LMB drag orbit  wheel zoom  Home frame  End file's camera  [ ] exposure\n"
                            "1 2 3 interp  C compare  G Gouraud  B Blinn/Phong  F5 reload  F12 shot  H help");
        ImGui::End();
    }
    ImGui::Render();
}

// ---- one frame
// ---------------------------------------------------------------------------------------------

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
    writePng(path, image);
    std::printf("%s\n", path.c_str());
    std::fflush(stdout);
}

// The last check on every frame (docs/lighting.md): the GPU counts fragments with a NaN or infinite color,
// and the viewer warns, on stderr once per run of bad frames and in the overlay while they last.
void reportNonFinite(Viewer& v, uint32_t slotIndex) {
    if (!v.slots[slotIndex].timestampsWritten) return; // the slot has not drawn yet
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
    if (!slot.timestampsWritten) return;
    uint64_t ticks[4];
    if (vkGetQueryPoolResults(v.ctx.device, slot.timestamps, 0, 4, sizeof ticks, ticks, sizeof(uint64_t),
                              VK_QUERY_RESULT_64_BIT) != VK_SUCCESS)
        return;
    const double ms = v.ctx.properties.limits.timestampPeriod * 1e-6;
    v.gpuMs = v.times.scene = double(ticks[1] - ticks[0]) * ms;
    v.times.blit = double(ticks[2] - ticks[1]) * ms;
    v.times.overlay = double(ticks[3] - ticks[2]) * ms;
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
void blitPanels(Viewer& v, FrameSlot& slot, const FramePlan& plan, VkImage target, bool screenshot) {
    VkCommandBuffer cmd = slot.commands.cmd;
    imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0,
                 VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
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
        if (screenshot) recordReadback(cmd, slot.targets[p], false);
    }
    imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                 VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                 VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
}

// The scene pass straight into the swapchain image (FramePlan::direct), with the slot's depth target; the
// image is left ready for the overlay.
void drawOnSwapchain(Viewer& v, FrameSlot& slot, uint32_t slotIndex, const FramePlan& plan,
                     uint32_t imageIndex, bool screenshot) {
    RenderTargets onSwapchain = slot.targets[0];
    onSwapchain.color.image = v.swapchain.images[imageIndex];
    onSwapchain.color.view = v.swapchain.views[imageIndex];
    onSwapchain.color.format = v.swapchain.format;
    // Without a screenshot the image stays a color attachment; the overlay pass's own dependency orders its
    // drawing after the scene's. A screenshot copies the scene out first, as the panels' targets are.
    onSwapchain.onSwapchain = !screenshot;
    VkCommandBuffer cmd = slot.commands.cmd;
    recordScene(v.renderer, cmd, onSwapchain, plan.settings, plan.pipelines[0], slotIndex);
    if (!screenshot) return;
    recordReadback(cmd, onSwapchain, false);
    imageBarrier(cmd, onSwapchain.color.image, VK_IMAGE_ASPECT_COLOR_BIT,
                 VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                 VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                 VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
}

// The frame's commands: the scene pass per panel, the blits to the swapchain image (or the one panel drawn
// on it), the overlay on top, with a timestamp after each; and the panels read back for a screenshot.
void recordFrame(Viewer& v, FrameSlot& slot, uint32_t slotIndex, const FramePlan& plan, uint32_t imageIndex,
                 bool screenshot) {
    VkCommandBuffer cmd = slot.commands.cmd;
    beginCommands(slot.commands);
    vkCmdResetQueryPool(cmd, slot.timestamps, 0, 4);
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, slot.timestamps, 0);
    if (plan.direct) {
        drawOnSwapchain(v, slot, slotIndex, plan, imageIndex, screenshot);
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, slot.timestamps, 1);
    } else {
        if (plan.lab) {
            recordLabScene(v.lab, cmd, slot.targets[0], plan.settings.background, slotIndex);
        } else {
            for (uint32_t p = 0; p < plan.panels; ++p)
                recordScene(v.renderer, cmd, slot.targets[p], plan.settings, plan.pipelines[p], slotIndex);
        }
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, slot.timestamps, 1);
        blitPanels(v, slot, plan, v.swapchain.images[imageIndex], screenshot);
    }
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, slot.timestamps, 2);
    VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass.renderPass = v.overlayPass;
    pass.framebuffer = v.framebuffers[imageIndex];
    pass.renderArea = {{0, 0}, v.swapchain.extent};
    vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, slot.timestamps, 3);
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
    slot.timestampsWritten = true;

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

// One frame in the slot: wait for its previous frame, acquire, plan, record, submit, present. False when the
// swapchain had to be recreated first and nothing was drawn.
bool drawFrame(Viewer& v, uint32_t slotIndex, bool lastFrame) {
    FrameSlot& slot = v.slots[slotIndex];
    auto waitStart = Clock::now();
    v.times.frame = std::chrono::duration<double, std::milli>(waitStart - v.frameStart).count();
    v.frameStart = waitStart;
    PL_VK(vkWaitForFences(v.ctx.device, 1, &slot.commands.fence, VK_TRUE, UINT64_MAX));
    v.times.wait = msSince(waitStart);
    auto cpuStart = Clock::now();
    readPreviousFrame(v, slot, slotIndex);

    uint32_t imageIndex = 0;
    auto acquireStart = Clock::now();
    VkResult acquired = vkAcquireNextImageKHR(v.ctx.device, v.swapchain.swapchain, UINT64_MAX,
                                              slot.imageAvailable, VK_NULL_HANDLE, &imageIndex);
    v.times.acquire = msSince(acquireStart);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) return recreateSwapchain(v), false;
    if (acquired != VK_SUBOPTIMAL_KHR) vkCheck(acquired, "vkAcquireNextImageKHR");
    PL_VK(vkResetFences(v.ctx.device, 1, &slot.commands.fence));

    bool screenshot = v.screenshotRequested || (lastFrame && !v.options.screenshot.empty());
    const FramePlan plan = planFrame(v, slot, slotIndex, screenshot);
    drawOverlay(v);
    if (lastFrame && !v.options.screenshot.empty()) v.screenshotPath = v.options.screenshot;
    recordFrame(v, slot, slotIndex, plan, imageIndex, screenshot);
    VkResult presented = submitAndPresent(v, slot, imageIndex);
    v.cpuMs = msSince(cpuStart) - v.times.present; // recording and submitting, not the present call

    if (screenshot) {
        PL_VK(vkWaitForFences(v.ctx.device, 1, &slot.commands.fence, VK_TRUE, UINT64_MAX));
        writeScreenshot(v, slot, plan);
        v.screenshotRequested = false;
        v.screenshotPath.clear();
    }
    if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR || v.framebufferResized)
        recreateSwapchain(v);
    else
        vkCheck(presented, "vkQueuePresentKHR");
    return true;
}

// --exposure auto takes its scale from one float frame at the window's size, by the rule `render` uses, and
// then holds it as a number of stops that [ and ] step, so the picture does not pump as the view changes.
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
            if (s.timestamps) vkDestroyQueryPool(v.ctx.device, s.timestamps, nullptr);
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

} // namespace

int runViewer(const ViewerOptions& options) {
    Viewer v;
    v.options = options;
    v.scene = loadScene(options.scenePath, options.load);
    for (const std::string& w : v.scene.warnings)
        std::fprintf(stderr, "phonglab: warning: %s\n", w.c_str());
    setCamera(v, v.scene.camera);
    v.bounds = sceneBounds(v.scene);
    for (const Light& l : v.scene.lights)
        v.aims.push_back(Aim::of(l.direction));
    v.variant = options.variant;

    if (!glfwInit()) throw Error("view: no display (GLFW could not initialize; is DISPLAY set?)");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw Error("view: GLFW finds no Vulkan loader");
    }
    try {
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
        ro.noperspective = options.noperspective;
        createRenderer(v.renderer, v.ctx, v.scene, ro);
        FrameSettings first;
        first.variant = v.variant;
        first.uber = options.uber;
        pipelineFor(v.renderer, pipelineKey(first, effectsOf(v.renderer, v.scene), v.variant.interp));
        v.exposureEv = startExposure(v, first);
        if (!options.labShaderDir.empty()) {
            createLabRenderer(v.lab, v.ctx, v.scene, kDisplayFormat, kFramesInFlight);
            if (!loadLabShaders(v)) throw Error(options.labShaderDir + ": the lab shaders do not build");
        }

        for (FrameSlot& s : v.slots) {
            s.commands = createCommandSlot(v.ctx, true); // signaled: the first frame's wait returns at once
            VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
            PL_VK(vkCreateSemaphore(v.ctx.device, &sem, nullptr, &s.imageAvailable));
            VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
            q.queryType = VK_QUERY_TYPE_TIMESTAMP;
            q.queryCount = 4;
            PL_VK(vkCreateQueryPool(v.ctx.device, &q, nullptr, &s.timestamps));
        }
        while (!recreateSwapchain(v))
            glfwWaitEventsTimeout(0.05);
        initImgui(v);

        int frames = 0;
        uint32_t slot = 0;
        auto last = std::chrono::steady_clock::now(), start = last;
        std::vector<double> cpuTimes, gpuTimes;
        std::vector<Viewer::Breakdown> breakdowns;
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
            bool lastFrame = options.frames > 0 && frames + 1 >= options.frames;
            if (!drawFrame(v, slot, lastFrame)) continue;
            cpuTimes.push_back(v.cpuMs);
            breakdowns.push_back(v.times);
            if (frames >= int(kFramesInFlight)) gpuTimes.push_back(v.gpuMs); // the slot's previous frame
            slot = (slot + 1) % kFramesInFlight;
            if (++frames >= options.frames && options.frames > 0) break;
        }
        if (options.frames > 0 && !cpuTimes.empty()) {
            auto median = [](std::vector<double> x) {
                if (x.empty()) return 0.0;
                std::nth_element(x.begin(), x.begin() + long(x.size() / 2), x.end());
                return x[x.size() / 2];
            };
            double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::fprintf(stderr,
                         "phonglab: view: %d frames at %ux%u in %.2f s: %.1f fps; CPU %.2f ms, GPU %.2f ms "
                         "(medians)\n",
                         frames, v.swapchain.extent.width, v.swapchain.extent.height, seconds,
                         frames / seconds, median(cpuTimes), median(gpuTimes));
            auto part = [&](double Viewer::Breakdown::*field) {
                std::vector<double> x;
                for (size_t i = kFramesInFlight; i < breakdowns.size(); ++i)
                    x.push_back(breakdowns[i].*field);
                return median(x);
            };
            std::fprintf(
                stderr,
                "phonglab: view: per frame (medians): GPU scene %.2f, blit %.2f, overlay %.2f ms; CPU wait "
                "%.2f, acquire %.2f, record and submit %.2f, present %.2f ms; frame %.2f ms\n",
                part(&Viewer::Breakdown::scene), part(&Viewer::Breakdown::blit),
                part(&Viewer::Breakdown::overlay), part(&Viewer::Breakdown::wait),
                part(&Viewer::Breakdown::acquire), median(cpuTimes), part(&Viewer::Breakdown::present),
                part(&Viewer::Breakdown::frame));
        }
    } catch (...) {
        destroyViewer(v);
        throw;
    }
    destroyViewer(v);
    checkValidation(v.ctx);
    return 0;
}

} // namespace pl
