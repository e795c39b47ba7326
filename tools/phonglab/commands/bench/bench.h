#pragma once
// phonglab bench: options and entry point (docs/bench.md).
#include "vulkan/vk_context.h"

#include <string>
#include <vector>

namespace pl {

struct BenchOptions {
    std::vector<std::string> scenes; // empty: interpolation (--quick) or lab08, multilight, interpolation
    std::string sceneDir;            // where the default scenes and lights256.gltf (for scaling) are
    std::string outDir;
    std::string rawExe; // phonglab-raw, the minimal Vulkan program to compare with
    bool quick = false;
    bool uber = false; // the pipeline of every axis but the pipeline axis itself
    uint32_t width = 640, height = 360;
    int warmup = 5, frames = 30;
    ContextOptions context;
};

int runBench(const BenchOptions& options);
// Redraws DIR/pareto.svg from DIR/report.json, without measuring again.
int replotBench(const std::string& dir);

} // namespace pl
