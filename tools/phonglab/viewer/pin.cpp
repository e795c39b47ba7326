// The pinned pixel (docs/viewer.md, "Asking a pixel why"): P, or a click that does not drag, pins the pixel
// under the mouse; the overlay shows phonglab explain's breakdown of it (with --lab-shaders, the lab's
// formula's), taken again as the lights move, the spot turns, the cut-off, the camera or the variant change,
// beside what the window shows there; X lets it go.
#include "viewer/state.h"

#include "lab/lab_uniforms.h"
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
    v.pin.window.reset(); // another pixel's, or the state's before the keys
    v.pin.taken = {};     // now
}

void unpin(Viewer& v) {
    v.pin = Viewer::Pin{};
}

namespace {

std::string rgbText(const glm::dvec3& c) {
    char text[96];
    std::snprintf(text, sizeof text, "(%.4g, %.4g, %.4g)", c.x, c.y, c.z);
    return text;
}

nlohmann::json rgbJson(const glm::dvec3& c) {
    return {c.x, c.y, c.z};
}

// The lab's terms at the pixel for every reading of the lab text: the ray through the pixel's center finds
// the surface (as the grader's geometry does for each pixel), and each reading shades it.
void takeLabTerms(Viewer& v, const PixelExplanation& hit, uint32_t width, uint32_t height) {
    LabPin& lab = v.pin.lab;
    lab.terms.clear();
    const Light light = v.scene.lights.empty() ? Light{} : v.scene.lights[v.selected];
    lab.rgb = declaresLabBonus(v.lab.program, v.lab.bindings);
    lab.readings = labInterpretations(light);
    const LabGeometry one = labGeometryOfPixel(v.scene, hit);
    const LabFrameState frame = labFrameState(v.scene, v.camera, light, double(width) / double(height));
    for (const LabInterpretation& reading : lab.readings)
        lab.terms.push_back(labPixelTerms(v.scene, one, frame, reading, 0, 0, LabMistake::None, lab.rgb));
}

// The reading whose total is nearest to what the window shows (the first before it is read).
size_t nearestReading(const Viewer& v) {
    size_t best = 0;
    double bestDistance = INFINITY;
    for (size_t i = 0; v.pin.window && i < v.pin.lab.terms.size(); ++i) {
        const glm::dvec3 d = asWindowStores(v.pin.lab.terms[i].total()) - *v.pin.window;
        if (glm::dot(d, d) < bestDistance) bestDistance = glm::dot(d, d), best = i;
    }
    return best;
}

// The lab's breakdown as the overlay shows it, and as the pinned line prints it.
void composeLab(Viewer& v, nlohmann::json& j) {
    const LabPin& lab = v.pin.lab;
    const size_t i = nearestReading(v);
    const LabPixelTerms& t = lab.terms[i];
    const std::string reading = describe(lab.readings[i], lab.rgb);
    std::string& out = v.pin.text;
    out = "the lab's formula" + std::string(lab.rgb ? " (the bonus's RGB model)" : "") + ", read as:\n  " +
          reading + "\n";
    j = {{"pixel", {v.pin.x, v.pin.y}},
         {"lab", true},
         {"reading", reading},
         {"hit", t.hit},
         {"reference", rgbJson(t.total())}};
    if (t.hit) {
        out += "  position P  " + rgbText(t.position) + ", N " + rgbText(t.normal) + "\n";
        out += "  N.L = " + std::to_string(t.nDotL) + ", lum = " + (t.lum ? "1" : "0 (no specular)") + "\n";
        out += "  distance " + std::to_string(t.distance) + ", attenuation " + std::to_string(t.attenuation) +
               ", spot " + std::to_string(t.spot) + "\n";
        out += "  emissive " + rgbText(t.emissive) + "\n  ambient  " + rgbText(t.ambient) + "\n  diffuse  " +
               rgbText(t.diffuse) + "\n  specular " + rgbText(t.specular) + "\n";
        j.update({{"position", rgbJson(t.position)},
                  {"normal", rgbJson(t.normal)},
                  {"n_dot_l", t.nDotL},
                  {"lum", t.lum ? 1 : 0},
                  {"distance", t.distance},
                  {"attenuation", t.attenuation},
                  {"spot", t.spot},
                  {"emissive", rgbJson(t.emissive)},
                  {"ambient", rgbJson(t.ambient)},
                  {"diffuse", rgbJson(t.diffuse)},
                  {"specular", rgbJson(t.specular)}});
    } else {
        out += "  the ray hits nothing: the background\n";
    }
    out += "\nreference (double)          " + rgbText(t.total()) + "\n";
    if (!v.pin.window) return;
    const glm::dvec3 stored = asWindowStores(t.total());
    out += "reference in 8 bits         " + rgbText(stored) + "\n";
    out += "your shaders show (8 bits)  " + rgbText(*v.pin.window) + "\n";
    out += "difference                  " + rgbText(*v.pin.window - stored) + "\n";
    j["gpu"] = rgbJson(*v.pin.window);
    j["difference"] = rgbJson(*v.pin.window - stored);
}

// The text (and the pinned line's object) from the terms last taken and the window's value. The line is
// printed once the window's value of the same frame as the terms is in (`read`), not a value read before.
void composePin(Viewer& v, bool read) {
    nlohmann::json j;
    if (!v.options.labShaderDir.empty()) {
        composeLab(v, j);
    } else {
        v.pin.report.gpu = v.pin.window;
        v.pin.text = explainText(v.pin.report);
        j = explainJson(v.pin.report);
    }
    if (v.pin.announce && read) {
        // For scripts and the window test: explain --json's object (the lab's terms with --lab-shaders), with
        // the window's value as gpu, on one line.
        std::printf("pinned %s\n", j.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace).c_str());
        std::fflush(stdout);
        v.pin.announce = false;
    }
}

} // namespace

// The breakdown at the viewer's state now: its camera, lights, variant, window size and exposure. The scene's
// camera stands in for the viewer's for the trace (the tracer reads the scene's). The next frame reads the
// window's value back.
void updatePin(Viewer& v) {
    if (!v.pin.on) return;
    const auto now = std::chrono::steady_clock::now();
    if (!v.pin.announce && std::chrono::duration<double>(now - v.pin.taken).count() < kPinRefreshSeconds)
        return;
    v.pin.taken = now;
    v.pin.why.clear();
    if (v.compare && v.options.labShaderDir.empty()) {
        v.pin.text.clear();
        v.pin.why = "C: a pinned pixel is explained in the single view";
        return;
    }
    const VkExtent2D e = v.swapchain.extent;
    if (v.pin.x >= e.width || v.pin.y >= e.height) return unpin(v); // the window shrank past it
    PixelReport& report = v.pin.report;
    report = PixelReport{};
    report.scenePath = v.options.scenePath;
    report.settings.width = e.width;
    report.settings.height = e.height;
    report.settings.variant = v.variant;
    report.gpuIsWindow = true;
    const Camera sceneCamera = v.scene.camera;
    v.scene.camera = v.camera;
    report.reference = explainReferencePixel(v.scene, report.settings, v.pin.x, v.pin.y);
    if (!v.options.labShaderDir.empty()) takeLabTerms(v, report.reference, e.width, e.height);
    v.scene.camera = sceneCamera;
    report.exposureScale = report.reference.id != kBackgroundId ? std::exp2(v.exposureEv) : 1.0;
    v.pin.readRequested = true;
    composePin(v, false);
}

void readPinnedPixel(Viewer& v, const uint8_t* t, bool bgra) {
    v.pin.readRequested = false;
    if (!v.pin.on) return;
    v.overlayDirty = true; // the breakdown now has the window's value
    v.pin.window = glm::dvec3(t[bgra ? 2 : 0], t[1], t[bgra ? 0 : 2]) / 255.0;
    composePin(v, true);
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
