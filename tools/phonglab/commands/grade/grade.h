#pragma once
// phonglab grade: options and entry point (docs/lab-shaders.md, "Grading").
#include "lab/lab_uniforms.h"
#include "scene/scene.h"
#include "vulkan/vk_context.h"

#include <string>
#include <vector>

namespace pl {

struct GradeOptions {
    std::vector<std::string> dirs; // lab solution folders
    std::string scenePath;
    LoadOptions load;
    LabBindings bindings; // the framework's names and the --uniform mappings
    uint32_t width = 320, height = 240;
    std::string reportDir;           // empty: no report
    std::string jsonPath, junitPath; // --json, --junit: results for gradebooks and CI (grade_results.h)
    double frameTimeoutSeconds = 30; // a frame that takes longer ends the run (an endless loop)
    ContextOptions context;
};

// Exit status: 0 when every folder passes every state, 1 otherwise.
int runGrade(const GradeOptions& options);

} // namespace pl
