// Every GLFW function phonglab calls, and every one Dear ImGui's GLFW backend (in libimgui.a) calls, defined
// here under its own name and forwarded to libglfw.so.3 once loadGlfw has opened it with RTLD_LOCAL. The
// executable does not link GLFW, so a function missing from this list is a link error naming it, and a
// definition that does not match glfw3.h's declaration is a compile error.
#include "viewer/glfw_library.h"

#include "core/error.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

// X(return type, name, parameters, arguments)
#define PL_GLFW_FUNCTIONS(X)                                                                                 \
    X(GLFWcursor*, glfwCreateStandardCursor, (int shape), (shape))                                           \
    X(GLFWwindow*, glfwCreateWindow,                                                                         \
      (int width, int height, const char* title, GLFWmonitor* monitor, GLFWwindow* share),                   \
      (width, height, title, monitor, share))                                                                \
    X(VkResult, glfwCreateWindowSurface,                                                                     \
      (VkInstance instance, GLFWwindow * window, const VkAllocationCallbacks* allocator,                     \
       VkSurfaceKHR* surface),                                                                               \
      (instance, window, allocator, surface))                                                                \
    X(void, glfwDestroyCursor, (GLFWcursor * cursor), (cursor))                                              \
    X(void, glfwDestroyWindow, (GLFWwindow * window), (window))                                              \
    X(const char*, glfwGetClipboardString, (GLFWwindow * window), (window))                                  \
    X(void, glfwGetCursorPos, (GLFWwindow * window, double* xpos, double* ypos), (window, xpos, ypos))       \
    X(void, glfwGetFramebufferSize, (GLFWwindow * window, int* width, int* height), (window, width, height)) \
    X(int, glfwGetInputMode, (GLFWwindow * window, int mode), (window, mode))                                \
    X(const float*, glfwGetJoystickAxes, (int jid, int* count), (jid, count))                                \
    X(const unsigned char*, glfwGetJoystickButtons, (int jid, int* count), (jid, count))                     \
    X(int, glfwGetKey, (GLFWwindow * window, int key), (window, key))                                        \
    X(int, glfwGetMouseButton, (GLFWwindow * window, int button), (window, button))                          \
    X(const char**, glfwGetRequiredInstanceExtensions, (uint32_t * count), (count))                          \
    X(double, glfwGetTime, (), ())                                                                           \
    X(int, glfwGetWindowAttrib, (GLFWwindow * window, int attrib), (window, attrib))                         \
    X(void, glfwGetWindowSize, (GLFWwindow * window, int* width, int* height), (window, width, height))      \
    X(void*, glfwGetWindowUserPointer, (GLFWwindow * window), (window))                                      \
    X(int, glfwInit, (), ())                                                                                 \
    X(void, glfwPollEvents, (), ())                                                                          \
    X(GLFWcharfun, glfwSetCharCallback, (GLFWwindow * window, GLFWcharfun callback), (window, callback))     \
    X(void, glfwSetClipboardString, (GLFWwindow * window, const char* string), (window, string))             \
    X(void, glfwSetCursor, (GLFWwindow * window, GLFWcursor * cursor), (window, cursor))                     \
    X(GLFWcursorenterfun, glfwSetCursorEnterCallback, (GLFWwindow * window, GLFWcursorenterfun callback),    \
      (window, callback))                                                                                    \
    X(void, glfwSetCursorPos, (GLFWwindow * window, double xpos, double ypos), (window, xpos, ypos))         \
    X(GLFWcursorposfun, glfwSetCursorPosCallback, (GLFWwindow * window, GLFWcursorposfun callback),          \
      (window, callback))                                                                                    \
    X(GLFWerrorfun, glfwSetErrorCallback, (GLFWerrorfun callback), (callback))                               \
    X(GLFWframebuffersizefun, glfwSetFramebufferSizeCallback,                                                \
      (GLFWwindow * window, GLFWframebuffersizefun callback), (window, callback))                            \
    X(void, glfwSetInputMode, (GLFWwindow * window, int mode, int value), (window, mode, value))             \
    X(GLFWkeyfun, glfwSetKeyCallback, (GLFWwindow * window, GLFWkeyfun callback), (window, callback))        \
    X(GLFWmonitorfun, glfwSetMonitorCallback, (GLFWmonitorfun callback), (callback))                         \
    X(GLFWmousebuttonfun, glfwSetMouseButtonCallback, (GLFWwindow * window, GLFWmousebuttonfun callback),    \
      (window, callback))                                                                                    \
    X(GLFWscrollfun, glfwSetScrollCallback, (GLFWwindow * window, GLFWscrollfun callback),                   \
      (window, callback))                                                                                    \
    X(GLFWwindowfocusfun, glfwSetWindowFocusCallback, (GLFWwindow * window, GLFWwindowfocusfun callback),    \
      (window, callback))                                                                                    \
    X(void, glfwSetWindowShouldClose, (GLFWwindow * window, int value), (window, value))                     \
    X(void, glfwSetWindowUserPointer, (GLFWwindow * window, void* pointer), (window, pointer))               \
    X(void, glfwTerminate, (), ())                                                                           \
    X(int, glfwVulkanSupported, (), ())                                                                      \
    X(void, glfwWaitEventsTimeout, (double timeout), (timeout))                                              \
    X(void, glfwWindowHint, (int hint, int value), (hint, value))                                            \
    X(int, glfwWindowShouldClose, (GLFWwindow * window), (window))

namespace {

struct GlfwFunctions {
#define PL_GLFW_POINTER(R, name, params, args) decltype(&::name) name = nullptr;
    PL_GLFW_FUNCTIONS(PL_GLFW_POINTER)
#undef PL_GLFW_POINTER
};

GlfwFunctions glfwFunctions;

template <typename F> F loaded(F f, const char* name) {
    if (!f) { // a call before loadGlfw: a bug in phonglab, not in its input
        std::fprintf(stderr, "phonglab: %s called before GLFW was loaded\n", name);
        std::abort();
    }
    return f;
}

} // namespace

extern "C" {
#define PL_GLFW_FORWARD(R, name, params, args)                                                               \
    R name params {                                                                                          \
        return loaded(glfwFunctions.name, #name) args;                                                       \
    }
PL_GLFW_FUNCTIONS(PL_GLFW_FORWARD)
#undef PL_GLFW_FORWARD
}

namespace pl::view {

void loadGlfw() {
    static std::once_flag once;
    static std::string failure;
    std::call_once(once, [] {
        constexpr const char* kLibrary = "libglfw.so.3";
        void* library = dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
        if (!library) {
            const char* why = dlerror();
            failure = std::string("view: cannot load ") + kLibrary + " (" + (why ? why : "no reason given") +
                      "); install libglfw3";
            return;
        }
        GlfwFunctions functions;
#define PL_GLFW_RESOLVE(R, name, params, args)                                                               \
    functions.name = reinterpret_cast<decltype(&::name)>(dlsym(library, #name));                             \
    if (!functions.name && failure.empty()) failure = std::string("view: ") + kLibrary + " has no " #name;
        PL_GLFW_FUNCTIONS(PL_GLFW_RESOLVE)
#undef PL_GLFW_RESOLVE
        if (failure.empty()) glfwFunctions = functions;
    });
    if (!failure.empty()) throw Error(failure);
}

} // namespace pl::view
