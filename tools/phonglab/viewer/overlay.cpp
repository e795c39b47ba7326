// The overlay: the lights as markers, the status panel, the light list.
#include "viewer/state.h"
#include "core/constants.h"
#include "core/untrusted_text.h"
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pl::view {
namespace {

void drawMarkers(Viewer& v) {
    // Each light as a small unlit marker at its position; a spot's marker shows its direction.
    VkExtent2D e = v.swapchain.extent;
    double aspect = double(e.width) / double(e.height);
    glm::dmat4 vp = viewProjection(v.camera, v.renderer.worldOffset, aspect);
    auto toScreen = [&](glm::dvec3 p, ImVec2& out) {
        glm::dvec4 c = vp * glm::dvec4(p - v.renderer.worldOffset, 1.0);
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

// Everything: timings, the variant, exposure, the light list with its editors, the material editor, errors.
void drawFullPanel(Viewer& v) {
    {
        ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
        ImGui::SetNextWindowBgAlpha(0.8f);
        ImGui::Begin("phonglab", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::Text("%s", v.ctx.properties.deviceName);
        ImGui::Text("CPU %.2f ms  GPU %.2f ms  %.1f fps  %zu draw calls for the file's %zu draws", v.cpuMs,
                    v.gpuMs, v.fps, drawCallsPerPass(v), v.scene.draws.size());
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
                            "1 2 3 interp  C compare  G Gouraud  B Blinn/Phong  F5 reload  F12 shot  H help\n"
                            "P or click: explain the pixel under the mouse  X: unpin  O: compact panel");
        ImGui::End();
    }
}

// A few lines in a corner, so that the scene stays in view (the lab's left box too): the frame's time, the
// variant, the selected light, and what needs attention; O opens the full panel.
void drawCompactPanel(Viewer& v) {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.6f);
    ImGui::Begin("phonglab (compact)", nullptr,
                 ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoInputs);
    ImGui::Text("%.1f fps  frame %.2f ms  scene %.2f ms  %zu draws", v.fps, v.times.frame, v.times.scene,
                drawCallsPerPass(v));
    ImGui::Text("%s%s | %s | %s", name(v.variant.interp), v.compare ? " (compare)" : "",
                name(v.variant.lighting), name(v.variant.specular));
    if (!v.scene.lights.empty()) {
        const Light& l = v.scene.lights[v.selected];
        ImGui::Text(
            "light %zu of %zu (%s)%s", v.selected + 1, v.scene.lights.size(), typeName(l.type),
            l.type == LightType::Spot
                ? (", cut-off " + std::to_string(int(std::lround(l.outerCone / kRadiansPerDegree))) + " deg")
                      .c_str()
                : "");
    }
    if (!v.shaderError.empty()) ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "shader error: O shows it");
    if (v.nonFiniteFragments) ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "NaN or infinite colors: O");
    ImGui::TextDisabled("O: full panel  H: hide  P: explain a pixel");
    ImGui::End();
}

} // namespace

// The pixels ImGui's vertices can reach, each clipped by its command's rectangle: the overlay pass covers
// them alone, as on llvmpipe a pass costs for the whole area it covers (docs/viewer.md, "The present floor").
static VkRect2D drawnArea(const ImDrawData& data, VkExtent2D extent) {
    float x0 = float(extent.width), y0 = float(extent.height), x1 = 0, y1 = 0;
    for (int l = 0; l < data.CmdListsCount; ++l) {
        const ImDrawList& list = *data.CmdLists[l];
        for (const ImDrawCmd& cmd : list.CmdBuffer) {
            float bx0 = cmd.ClipRect.z, by0 = cmd.ClipRect.w, bx1 = cmd.ClipRect.x, by1 = cmd.ClipRect.y;
            for (unsigned e = cmd.IdxOffset;
                 e < cmd.IdxOffset + cmd.ElemCount && e < unsigned(list.IdxBuffer.Size); ++e) {
                const ImVec2 p = list.VtxBuffer[list.IdxBuffer[int(e)] + int(cmd.VtxOffset)].pos;
                bx0 = std::min(bx0, p.x), by0 = std::min(by0, p.y), bx1 = std::max(bx1, p.x),
                by1 = std::max(by1, p.y);
            }
            x0 = std::min(x0, std::max(bx0, cmd.ClipRect.x) - data.DisplayPos.x);
            y0 = std::min(y0, std::max(by0, cmd.ClipRect.y) - data.DisplayPos.y);
            x1 = std::max(x1, std::min(bx1, cmd.ClipRect.z) - data.DisplayPos.x);
            y1 = std::max(y1, std::min(by1, cmd.ClipRect.w) - data.DisplayPos.y);
        }
    }
    const auto clampTo = [](float value, uint32_t limit) {
        return uint32_t(std::clamp(value, 0.0f, float(limit)));
    };
    const uint32_t left = clampTo(std::floor(x0), extent.width), top = clampTo(std::floor(y0), extent.height);
    const uint32_t right = clampTo(std::ceil(x1) + 1, extent.width),
                   bottom = clampTo(std::ceil(y1) + 1, extent.height);
    if (right <= left || bottom <= top) return {{0, 0}, {1, 1}}; // nothing drawn: the smallest pass
    return {{int32_t(left), int32_t(top)}, {right - left, bottom - top}};
}

void drawOverlay(Viewer& v) {
    // The figures refresh ten times a second, which at the frame rate would only flicker; input, held keys,
    // a pin's readback and a new swapchain build it at once. Built every frame, it kept the viewer's frame
    // from its floor on llvmpipe (docs/viewer.md, "The present floor").
    constexpr auto kOverlayRefresh = std::chrono::milliseconds(100);
    const auto now = std::chrono::steady_clock::now();
    if (!v.overlayDirty && now - v.overlayBuilt < kOverlayRefresh && ImGui::GetDrawData()) return;
    v.overlayDirty = false;
    v.overlayBuilt = now;
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    drawMarkers(v);
    drawPin(v);
    if (v.overlay) (v.fullOverlay ? drawFullPanel : drawCompactPanel)(v);
    ImGui::Render();
    v.overlayArea = drawnArea(*ImGui::GetDrawData(), v.swapchain.extent);
}

} // namespace pl::view
