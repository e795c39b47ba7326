// view: the desktop viewer's options (docs/viewer.md).
#include "cli/commands.h"
#include "cli/options.h"
#include "core/error.h"
#include "support/data_paths.h"
#include "viewer/viewer.h"

#include <cstdio>
#include <filesystem>

namespace pl::cli {

int view(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab view [SCENE] [options]\n\n"
            "Opens SCENE (default scenes/lab08.gltf) in a window. Keys: F spot on/off, arrows aim the spot,\n"
            "=/- widen/narrow its cut-off, Tab next light, W A S D Q E move the light (right mouse button\n"
            "held: fly the camera, mouse look), left drag orbit the scene, wheel zoom, Home frame the "
            "scene,\n"
            "End the file's camera, [ ] exposure -/+ half a stop, 1 2 3 flat/smooth/noperspective, C the\n"
            "three side by side, G per-vertex/per-fragment lighting, B Blinn/Phong, F5 reload shaders,\n"
            "F12 screenshot, H overlay, Esc quit.\n\n"
            "  --size WxH                 window size (default 1280x720)\n"
            "  --no-vsync                 present without waiting for vertical blank\n"
            "  --frames N                 quit after N frames\n"
            "  --screenshot F.png         with --frames: write the last frame's image\n"
            "  --screenshot-dir DIR       where F12 writes phonglab-NNNN.png (default .)\n"
            "  --shaders DIR              GLSL that F5 recompiles (default: the source tree's shaders/)\n"
            "  --lab-shaders DIR          draw with a lab solution's VertexShader.glsl and "
            "FragmentShader.glsl\n"
            "                             (the lab framework's style; F5 reloads them; docs/lab-shaders.md)\n"
            "  --uniform NAME=QUANTITY    with --lab-shaders: fill uniform NAME with QUANTITY (repeatable;\n"
            "                             phonglab grade --help lists them)\n"
            "  --no-light-lists           every object loops over every light (for benchmarks)\n"
            "  --separate-draws           one draw call per primitive or material run, not merged (for "
            "benchmarks)\n"
            "  --present-floor            with --frames: the scene pass presented, no overlay or timestamps\n"
            "                             (the floor the viewer's frame is measured against)\n"
            "  --exposure EV|auto         the start exposure (auto: from the first frame, as render's)\n"
            "  --interp, --lighting, --specular, --camera, --no-default-lights, --toggle-spot,\n"
            "  --noperspective-path as for render\n%s",
            kDeviceOptionsHelp);
        return 0;
    }
    Args a = parse(argc, argv,
                   {"--size", "--interp", "--lighting", "--specular", "--camera", "--asset-root", "--device",
                    "--frames", "--screenshot", "--screenshot-dir", "--shaders", "--pipeline", "--exposure",
                    "--noperspective-path", "--lab-shaders", "--uniform"},
                   {"--validation", "--no-vsync", "--no-light-lists", "--separate-draws",
                    "--no-default-lights", "--toggle-spot", "--present-floor"});
    ViewerOptions o;
    FrameSettings f = frameSettings(a);
    o.variant = f.variant;
    o.exposure = {f.autoExposure, f.exposureEv};
    o.noperspective = noperspectivePath(a);
    o.uber = f.uber;
    o.lightLists = !a.flag("--no-light-lists");
    o.mergeDraws = !a.flag("--separate-draws");
    o.presentFloor = a.flag("--present-floor");
    if (a.has("--size")) o.width = f.width, o.height = f.height;
    if (a.positional.size() > 1) throw Usage("expects at most one SCENE");
    o.scenePath = a.positional.empty() ? "scenes/lab08.gltf" : a.positional[0];
    if (a.positional.empty() && !std::filesystem::exists(o.scenePath)) // started outside the source tree
        o.scenePath = dataPath("scenes/lab08.gltf");
    o.load = loadOptions(a);
    o.vsync = !a.flag("--no-vsync");
    o.frames = int(countOption(a, "--frames", 0, 1, INT_MAX));
    o.screenshot = a.get("--screenshot");
    o.screenshotDir = a.get("--screenshot-dir", ".");
    o.shaderDir = a.get("--shaders", dataPath("shaders"));
    o.labShaderDir = a.get("--lab-shaders");
    if (!o.labShaderDir.empty()) {
        // One line for a folder that is not there, before any window opens (its files' errors are the
        // folder's own lines).
        std::error_code ec;
        const auto st = std::filesystem::status(o.labShaderDir, ec);
        if (!std::filesystem::is_directory(st))
            throw Error(
                o.labShaderDir + ": --lab-shaders " +
                (std::filesystem::exists(st) ? "names something that is not a folder" : "names no folder"));
    }
    if (o.presentFloor && (o.frames == 0 || !o.labShaderDir.empty() || a.has("--screenshot")))
        throw Usage("--present-floor needs --frames, and takes neither --lab-shaders nor --screenshot");
    if (a.has("--uniform") && o.labShaderDir.empty()) throw Usage("--uniform needs --lab-shaders");
    o.labBindings = labBindings(a);
    o.context = contextOptions(a);
    return runViewer(o);
}

} // namespace pl::cli
