// Keys and the mouse: the lab's keys on the lights, the camera's fly, orbit and zoom, the variant keys,
// F5.
#include "viewer/state.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/untrusted_text.h"
#include "lab/lab_folder.h"
#include "lab/lab_infer.h"
#include <imgui.h>
#include <glm/gtc/matrix_transform.hpp>
#include <algorithm>
#include <cstdio>
#include <utility>

namespace pl::view {
namespace {

void toggleSelectedSpot(Viewer& v) {
    if (v.scene.lights.empty()) return;
    // The modules the first press needs, made while the window opened (unused where the light or the
    // variant changed since). Not done yet, they are waited for: no longer than making them here.
    if (v.specializingAhead.valid())
        adoptSpecializedSpirv(v.renderer.library->spirvCache, v.specializingAhead.get());
    Light& l = v.scene.lights[v.selected];
    toggleSpot(l);
    if (l.type != LightType::Directional) l.direction = v.aims[v.selected].direction();
}

} // namespace

// The camera exactly as given (the file's, or the framing camera of Home), with the fly and orbit angles
// taken from it.
void setCamera(Viewer& v, const Camera& camera) {
    v.camera = camera;
    glm::dvec3 forward = -camera.rotation[2];
    v.cameraYaw = std::atan2(-forward.x, -forward.z);
    v.cameraPitch = std::asin(std::clamp(forward.y, -1.0, 1.0));
}

namespace {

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

} // namespace

// Mouse input arrives as events rather than being polled per frame, so that a quick drag counts in full.
void onMouseButton(GLFWwindow* window, int button, int action, int) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    v->overlayDirty = true; // what the overlay shows may follow this event
    if (action == GLFW_PRESS) glfwGetCursorPos(window, &v->lastCursorX, &v->lastCursorY);
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    bool overOverlay = v->imguiReady && ImGui::GetIO().WantCaptureMouse;
    bool flying = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    if (action == GLFW_PRESS && !overOverlay && !flying) {
        v->orbiting = true;
        v->orbitDistance = glm::length(v->camera.position - v->bounds.center);
        v->pressX = v->lastCursorX;
        v->pressY = v->lastCursorY;
    } else if (action == GLFW_RELEASE) {
        double x = 0, y = 0;
        glfwGetCursorPos(window, &x, &y);
        // A click that did not drag (the orbit did not turn): pin the pixel.
        if (v->orbiting && std::abs(x - v->pressX) < 3 && std::abs(y - v->pressY) < 3) pinUnderCursor(*v);
        v->orbiting = false;
    }
}

void onCursor(GLFWwindow* window, double x, double y) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    v->overlayDirty = true; // what the overlay shows may follow this event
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
    v->overlayDirty = true; // what the overlay shows may follow this event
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

namespace {

void setInterp(Viewer& v, Interp interp) {
    v.variant.interp = interp;
    v.compare = false;
}

} // namespace

// The lab solution's shaders, compiled and given to the lab renderer; on any error the pipeline before stays,
// and the errors ("file:line: message") go to the overlay and stderr. False when nothing was kept.
bool loadLabShaders(Viewer& v) {
    // The shaders in what the student handed in: the folder, or the framework's tree around them.
    const std::string dir = findLabShaders(v.options.labShaderDir).shaders;
    LabBindings bindings = v.options.labBindings;
    std::string errors = addFolderLabBindings(bindings, dir);
    LabProgram program = compileLabProgram(dir);
    errors += program.errors;
    if (errors.empty()) try {
            // The student's own uniforms given their likeliest meaning from the text (docs/lab-shaders.md).
            std::vector<std::string> inferred;
            bindings = withTextInference(program, std::move(bindings), &inferred);
            if (!inferred.empty() && !v.lab.pipeline) { // said once, at the first load
                std::string list;
                for (const std::string& u : inferred)
                    list += (list.empty() ? "" : "; ") + u;
                warn(dir + ": inferred: " + list);
            }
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

namespace {

void reloadLabShaders(Viewer& v) {
    if (loadLabShaders(v))
        std::fprintf(stderr, "phonglab: view: lab shaders reloaded from %s\n",
                     printable(v.options.labShaderDir).c_str());
}

} // namespace

void onKey(GLFWwindow* window, int key, int, int action, int) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    v->overlayDirty = true;           // what the overlay shows may follow this event
    if (action != GLFW_PRESS) return; // once per press; held keys are read each frame in applyHeldKeys
    if (v->imguiReady && ImGui::GetIO().WantCaptureKeyboard) return; // typing into the overlay
    switch (key) {
    case GLFW_KEY_ESCAPE:
        glfwSetWindowShouldClose(window, GLFW_TRUE);
        break;
    case GLFW_KEY_F:
        toggleSelectedSpot(*v);
        break;
    case GLFW_KEY_P:
        pinUnderCursor(*v);
        break;
    case GLFW_KEY_X:
        unpin(*v);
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
    case GLFW_KEY_O:
        v->fullOverlay = !v->fullOverlay;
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
            warn("view: shader reload failed, keeping the previous pipelines");
            printErrorLines(errors, v->options.shaderDir); // each its own phonglab: line, escaped
            break;
        }
        vkDeviceWaitIdle(v->ctx.device);
        for (auto& [k, p] : rebuilt) {
            vkDestroyPipeline(v->ctx.device, v->renderer.library->pipelines[k], nullptr);
            v->renderer.library->pipelines[k] = p;
        }
        // v->renderer.library->shaderDir stays: variants built later come from disk too.
        v->shaderError.clear();
        std::fprintf(stderr, "phonglab: view: shaders reloaded from %s\n",
                     printable(v->options.shaderDir).c_str());
        break;
    }
    default:
        break;
    }
}

void onResize(GLFWwindow* window, int, int) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(window));
    v->framebufferResized = v->overlayDirty = true;
}

// Continuous controls, scaled by the frame time so speed does not depend on the frame rate.
void applyHeldKeys(Viewer& v, double dt) {
    GLFWwindow* w = v.window;
    if (v.imguiReady && ImGui::GetIO().WantCaptureKeyboard) return;
    auto held = [&](int key) { return glfwGetKey(w, key) == GLFW_PRESS ? 1.0 : 0.0; };
    bool flying = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    glm::dvec3 move(held(GLFW_KEY_D) - held(GLFW_KEY_A), held(GLFW_KEY_E) - held(GLFW_KEY_Q),
                    held(GLFW_KEY_S) - held(GLFW_KEY_W));
    const double pitch = held(GLFW_KEY_UP) - held(GLFW_KEY_DOWN),
                 yaw = held(GLFW_KEY_RIGHT) - held(GLFW_KEY_LEFT);
    if (move != glm::dvec3(0.0) || pitch != 0 || yaw != 0) v.overlayDirty = true; // the light's figures move
    const double speed = 1.5;                                                     // units per second
    if (flying) {
        v.camera.position += v.camera.rotation * move * (speed * dt);
    } else if (!v.scene.lights.empty()) {
        v.scene.lights[v.selected].position += move * (speed * dt);
        const double turn = 60 * kRadiansPerDegree; // per second
        Aim& aim = v.aims[v.selected];
        aim.pitch = std::clamp(aim.pitch + pitch * turn * dt, -kPi / 2, kPi / 2);
        aim.yaw += yaw * turn * dt;
        if (v.scene.lights[v.selected].type != LightType::Point)
            v.scene.lights[v.selected].direction = aim.direction();
    }
}

} // namespace pl::view
