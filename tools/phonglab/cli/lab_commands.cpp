// grade: a lab solution's shaders against the lab's reference (docs/lab-shaders.md).
#include "cli/commands.h"
#include "cli/options.h"
#include "support/data_paths.h"
#include "commands/grade/grade.h"
#include "commands/grade/grade_results.h"
#include "lab/lab_uniforms.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace pl::cli {

namespace {

std::string quantityHelp() {
    std::string text;
    for (const LabQuantityInfo& q : labQuantities())
        text += "    " + std::string(q.name) +
                std::string(20 - std::min<size_t>(19, std::strlen(q.name)), ' ') + q.what + "\n";
    return text;
}

} // namespace

int grade(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab grade DIR... [options]\n\n"
            "Grades lab solutions: each DIR holds VertexShader.glsl and FragmentShader.glsl in the lab\n"
            "framework's style (#version 330, loose uniforms), or a copy of the framework with them in\n"
            "src/lab_m1/lab8/shaders/ or Source/Laboratoare/Laborator8/Shaders/. Renders the lab's states "
            "(point light, spot "
            "on,\n"
            "spot rotated, cut-off widened and narrowed, and diagnostic ones) with the solution and with "
            "the\n"
            "lab's reference; one PASS/FAIL line per state with the likeliest cause of a failure. With "
            "several\n"
            "DIRs: one line per folder and a summary. Exit 0 when all pass, 1 otherwise, 2 on bad usage.\n"
            "(docs/lab-shaders.md)\n\n"
            "  --scene SCENE              the scene (default scenes/lab08.gltf); its first point or spot "
            "light\n"
            "                             is the lab's (without one: phonglab's default key light)\n"
            "  --uniform NAME=QUANTITY    fill the solution's uniform NAME with QUANTITY (repeatable); the\n"
            "                             framework's names (Model, View, Projection, light_position, ...)\n"
            "                             are filled without it; DIR/phonglab-uniforms.txt may hold the\n"
            "                             same NAME=QUANTITY lines, one per line. Quantities:\n%s"
            "  --out REPORT_DIR           write report.md and, per state, the solution's frame, the "
            "reference\n"
            "                             and a heat map of the difference\n"
            "  --json FILE                the results as JSON (schema phonglab-grade/1: per folder the\n"
            "                             verdict, reading, inferred uniforms, per state the share off and\n"
            "                             the cause)\n"
            "  --junit FILE               the results as JUnit XML: a test case per state, for CI's test "
            "views\n"
            "  --summary A.json B.json... join the --json files of many jobs: their lines, and with --out\n"
            "                             the summary.md one call would write (also --json, --junit)\n"
            "  --size WxH                 frame size (default 320x240)\n"
            "  --timeout SECONDS          a folder whose shaders take longer to compile fails alone; a "
            "frame\n"
            "                             that takes longer to draw (an endless loop) ends the run, exit 1\n"
            "                             (default 30)\n"
            "  --camera, --asset-root     as for render\n%s",
            quantityHelp().c_str(), kDeviceOptionsHelp);
        return 0;
    }
    Args a = parse(argc, argv,
                   {"--scene", "--uniform", "--out", "--size", "--camera", "--asset-root", "--device",
                    "--timeout", "--json", "--junit"},
                   {"--validation", "--summary"});
    GradeOptions o;
    if (a.flag("--summary")) {
        // Many jobs' results joined (docs/lab-shaders.md, "Results for CI and gradebooks").
        if (a.positional.empty()) throw Usage("--summary expects the results files (--json) of the jobs");
        for (const char* option : {"--scene", "--uniform", "--size", "--camera", "--asset-root", "--timeout"})
            if (a.has(option))
                throw Usage(std::string("--summary joins results; ") + option + " does not apply");
        return runGradeSummary(a.positional, a.get("--out"), a.get("--json"), a.get("--junit"));
    }
    if (a.positional.empty()) throw Usage("expects at least one lab solution folder");
    o.dirs = a.positional;
    o.bindings = labBindings(a);
    o.scenePath = a.get("--scene", "scenes/lab08.gltf");
    if (!a.has("--scene") && !std::filesystem::exists(o.scenePath)) // started outside the source tree
        o.scenePath = dataPath("scenes/lab08.gltf");
    if (a.has("--size")) parseSize(a.get("--size"), o.width, o.height);
    o.load = loadOptions(a);
    o.load.defaultLights = true;
    o.reportDir = a.get("--out");
    o.jsonPath = a.get("--json");
    o.junitPath = a.get("--junit");
    o.frameTimeoutSeconds = realOption(a, "--timeout", 30, 0.001);
    if (o.frameTimeoutSeconds > 1e6) throw Usage("--timeout: at most 1000000 seconds");
    o.context = contextOptions(a);
    return runGrade(o);
}

} // namespace pl::cli
