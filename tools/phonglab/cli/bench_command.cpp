// bench: what accuracy costs in time (docs/bench.md).
#include "cli/commands.h"
#include "cli/options.h"
#include "commands/bench/bench.h"
#include "support/data_paths.h"

#include <cstdio>
#include <filesystem>

namespace pl::cli {

int bench(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab bench [SCENE...] --out DIR [--quick] [--size WxH] [--frames N] [--warmup N]\n\n"
            "For each scene (default: lab08, multilight, interpolation; with --quick the interpolation scene "
            "alone)\n"
            "and each variant along the accuracy axes (interpolation, vertex/fragment lighting, "
            "specialized/uber\n"
            "pipeline, float16/32/64 precision, 1x/4x MSAA, sphere tessellation where the scene has analytic "
            "spheres)\n"
            "it times frames on the device (GPU time from timestamps, CPU time, fragment invocations) and "
            "measures\n"
            "the error against the reference; then time against light count and resolution, and lab08's "
            "draw\n"
            "against phonglab-raw, the minimal Vulkan program (1920x1080; --quick 640x360). Writes "
            "DIR/report.json,\n"
            "DIR/report.md and DIR/pareto.svg.\n\n"
            "  --quick          one scene, fewer levels and frames: a few seconds on two cores\n"
            "  --size WxH       frame size (default 640x360; --quick 320x180)\n"
            "  --frames N       timed frames per variant after the warm-up (default 30; --quick 10)\n"
            "  --warmup N       frames before timing (default 5; --quick 2)\n"
            "  --replot DIR     redraw DIR/pareto.svg from DIR/report.json without measuring\n"
            "  --pipeline specialized|uber  the pipeline of every axis but the pipeline axis (default "
            "specialized)\n%s",
            kDeviceOptionsHelp);
        return 0;
    }
    Args a =
        parse(argc, argv, {"--out", "--size", "--frames", "--warmup", "--device", "--replot", "--pipeline"},
              {"--quick", "--validation"});
    if (a.has("--replot")) return replotBench(a.get("--replot"));
    if (!a.has("--out")) throw Usage("needs --out DIR");
    BenchOptions o;
    o.quick = a.flag("--quick");
    if (o.quick) o.width = 320, o.height = 180, o.frames = 10, o.warmup = 2;
    if (a.has("--size")) parseSize(a.get("--size"), o.width, o.height);
    o.frames = int(countOption(a, "--frames", o.frames, 1, INT_MAX));
    o.warmup = int(countOption(a, "--warmup", o.warmup, 0, INT_MAX));
    o.uber = frameSettings(a).uber;
    o.scenes = a.positional;
    o.sceneDir = std::filesystem::exists("scenes/lab08.gltf") ? "scenes" : dataPath("scenes");
    o.outDir = a.get("--out");
    o.rawExe = (std::filesystem::canonical("/proc/self/exe").parent_path() / "phonglab-raw").string();
    o.context = contextOptions(a);
    return runBench(o);
}

} // namespace pl::cli
