#pragma once
// phonglab view: options and entry point.
#include "core/exposure.h"
#include "lab/lab_uniforms.h"
#include "scene/scene.h"
#include "core/shading.h"
#include "vulkan/vk_context.h"

#include <string>

namespace pl {

struct ViewerOptions {
    std::string scenePath;
    LoadOptions load;
    uint32_t width = 1280, height = 720; // window size in screen coordinates
    bool vsync = true;
    int frames = 0;                  // quit after this many frames; 0: run until closed
    std::string screenshot;          // write the last frame here (with --frames)
    std::string screenshotDir = "."; // where F12 writes phonglab-NNNN.png
    std::string shaderDir;           // where F5 reads the GLSL
    // --lab-shaders: a lab solution's VertexShader.glsl and FragmentShader.glsl draw the scene instead of
    // phonglab's pipelines (docs/lab-shaders.md); F5 reloads them. Empty: phonglab's own.
    std::string labShaderDir;
    LabBindings labBindings = frameworkBindings(); // and --uniform NAME=QUANTITY
    ShadingVariant variant;
    Exposure exposure; // the start; [ and ] step it. Auto: from the first frame, then held
    NoPerspectivePath noperspective = NoPerspectivePath::Auto;
    bool uber = false;      // the uber pipeline instead of specialized ones
    bool lightLists = true; // per-draw light lists
    bool mergeDraws = true; // RendererOptions::mergeDraws
    // Draw the scene pass and present it, nothing else, for --frames: the floor the viewer's frame is
    // measured against (docs/viewer.md, "The present floor").
    bool presentFloor = false;
    ContextOptions context;
};

int runViewer(const ViewerOptions& options);

} // namespace pl
