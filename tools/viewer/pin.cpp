// The pinned pixel (docs/viewer.md, "Asking a pixel why"): P, or a click that does not drag, pins the pixel
// under the mouse; the overlay shows phonglab explain's breakdown of it, taken again as the lights move, the
// spot turns, the cut-off, the camera or the variant change; X lets it go.
#include "viewer/state.h"

#include "explain.h"
#include "reference/reference.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pl::view {
namespace {

// How often a pinned pixel's terms are taken again: the tracer's BVH is built each time (a few ms on lab08).
constexpr double kPinRefreshSeconds = 0.1;

// The window's cursor position in framebuffer pixels (they differ on a display that scales).
bool cursorPixel(Viewer& v, uint32_t& x, uint32_t& y) {
    double cx = 0, cy = 0;
    int ww = 0, wh = 0;
    glfwGetCursorPos(v.window, &cx, &cy);
    glfwGetWindowSize(v.window, &ww, &wh);
    const VkExtent2D e = v.swapchain.extent;
    if (ww <= 0 || wh <= 0) return false;
    const double px = cx * e.width / ww, py = cy * e.height / wh;
    if (!(px >= 0 && py >= 0 && px < e.width && py < e.height)) return false;
    x = uint32_t(px);
    y = uint32_t(py);
    return true;
}

} // namespace

void pinUnderCursor(Viewer& v) {
    uint32_t x = 0, y = 0;
    if (!cursorPixel(v, x, y)) return;
    v.pin.on = true;
    v.pin.x = x;
    v.pin.y = y;
    v.pin.announce = true;
    v.pin.taken = {}; // now
}

void unpin(Viewer& v) {
    v.pin = Viewer::Pin{};
}

// The breakdown at the viewer's state now: its camera, lights, variant, window size and exposure. The scene's
// camera stands in for the viewer's for the trace (the tracer reads the scene's).
void updatePin(Viewer& v) {
    if (!v.pin.on) return;
    const auto now = std::chrono::steady_clock::now();
    if (!v.pin.announce && std::chrono::duration<double>(now - v.pin.taken).count() < kPinRefreshSeconds)
        return;
    v.pin.taken = now;
    v.pin.why.clear();
    if (v.compare || !v.options.labShaderDir.empty()) {
        v.pin.text.clear();
        v.pin.why = v.compare ? "C: a pinned pixel is explained in the single view"
                              : "with --lab-shaders, phonglab grade's report explains the lab's formula";
        return;
    }
    const VkExtent2D e = v.swapchain.extent;
    if (v.pin.x >= e.width || v.pin.y >= e.height) return unpin(v); // the window shrank past it
    PixelReport report;
    report.scenePath = v.options.scenePath;
    report.settings.width = e.width;
    report.settings.height = e.height;
    report.settings.variant = v.variant;
    const Camera sceneCamera = v.scene.camera;
    v.scene.camera = v.camera;
    report.reference = explainReferencePixel(v.scene, report.settings, v.pin.x, v.pin.y);
    v.scene.camera = sceneCamera;
    report.exposureScale = report.reference.id != kBackgroundId ? std::exp2(v.exposureEv) : 1.0;
    v.pin.text = explainText(report);
    if (v.pin.announce) {
        // For scripts and the window test: the same object as phonglab explain --json, on one line.
        std::printf("pinned %s\n", explainJson(report).dump().c_str());
        std::fflush(stdout);
        v.pin.announce = false;
    }
}

void drawPin(Viewer& v) {
    if (!v.pin.on) return;
    int ww = 0, wh = 0;
    glfwGetWindowSize(v.window, &ww, &wh);
    const VkExtent2D e = v.swapchain.extent;
    const ImVec2 at(float((v.pin.x + 0.5) * ww / e.width), float((v.pin.y + 0.5) * wh / e.height));
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    draw->AddCircle(at, 6.0f, IM_COL32(255, 255, 0, 255), 0, 1.5f);
    draw->AddLine(ImVec2(at.x - 10, at.y), ImVec2(at.x + 10, at.y), IM_COL32(255, 255, 0, 255));
    draw->AddLine(ImVec2(at.x, at.y - 10), ImVec2(at.x, at.y + 10), IM_COL32(255, 255, 0, 255));
    if (!v.overlay) return;
    ImGui::SetNextWindowPos(ImVec2(float(ww) - 8, 8), ImGuiCond_FirstUseEver, ImVec2(1, 0));
    ImGui::SetNextWindowBgAlpha(0.8f);
    std::string title = "pixel " + std::to_string(v.pin.x) + "," + std::to_string(v.pin.y) + " (X: unpin)";
    ImGui::Begin(title.c_str(), nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    if (!v.pin.why.empty())
        ImGui::TextDisabled("%s", v.pin.why.c_str());
    else
        ImGui::TextUnformatted(v.pin.text.c_str());
    ImGui::End();
}

} // namespace pl::view
