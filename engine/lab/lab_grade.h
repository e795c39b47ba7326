#pragma once
// Grading a lab solution (docs/lab-shaders.md, "Grading"): its frames in the lab's states, each held against
// the lab reference in every interpretation the lab allows, and a failed state against references that make
// each known mistake, for the likeliest cause.
#include "lab/lab_reference.h"
#include "lab/lab_renderer.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pl {

struct LabState {
    std::string name;        // "point light", "spot on", ...
    bool diagnostic = false; // chosen by phonglab to expose a mistake, not one of the lab's own
    LabFrameState frame;
};
// The lab's states from the scene's first light (as the file starts it, point or spot): point light, spot
// on, spot rotated, cut-off widened and narrowed; and the diagnostic ones. A scene without a point or spot
// light is graded under phonglab's default key light (scene_defaults.h), with a warning.
std::vector<LabState> labStates(const Scene& scene, double aspect);

// A failed state's pixel furthest from the reference, taken apart: the reference's terms there, the
// solution's value, and which term accounts for the difference (docs/lab-shaders.md, "Asking a pixel why").
struct LabWorstPixel {
    uint32_t x = 0, y = 0; // from the top left, as in the report's PNGs
    glm::dvec3 solution{0.0}, reference{0.0};
    LabPixelTerms terms;
    std::string accountedBy; // one sentence; empty where no term accounts for it
};

struct LabStateGrade {
    std::string state;
    bool diagnostic = false;
    bool pass = false;
    LabDifference difference;        // against the matched (or nearest) interpretation
    size_t nonFinite = 0;            // channel values the solution wrote as NaN or infinity
    std::optional<LabMistake> cause; // the mistake the frames prove, where one does
    std::string evidence;            // what the frames showed of it ("at 312 pixels where N.L < 0 ...")
    std::string term;                // where no cause is proven: which term of the formula differs, and how
    std::optional<LabWorstPixel> worst;
    Image frame, reference;
};
struct LabGrade {
    std::string dir;
    std::string errors; // the program did not compile, link or fit: nothing rendered
    std::vector<std::string> unfilled;
    std::vector<std::string> inferred; // "`type_of_light` = spot switch, 1 when on (0 when off)"
    bool pass = false;
    LabInterpretation interpretation; // the one matched in every state, or else the nearest
    bool bonus = false;               // judged against the bonus's full RGB model (declaresLabBonus)
    std::vector<LabStateGrade> states;
};

// What grading draws with, made once for any number of solutions: the scene with the lab's states, and, where
// the scene has analytic spheres (lab08's), the same scene with them as coarse 12-segment meshes, on which a
// normal not normalized per fragment or lighting per vertex shows (on lab08's 96-segment sphere they are
// below a pixel's worth).
struct LabGrader {
    struct Stage {
        Scene scene;
        LabGeometry geometry;
        LabRenderer renderer;
        std::vector<LabState> states;
        bool bonus = false; // drawn only for solutions that declare the bonus's RGB constants
    };
    std::vector<std::unique_ptr<Stage>> stages; // the renderers hold their own addresses' worth of state
    uint32_t width = 0, height = 0;
    double folderTimeoutSeconds = 30; // a solution's frames together, as each one's (--timeout)
};
void createLabGrader(LabGrader& grader, Context& ctx, const Scene& scene, uint32_t width, uint32_t height,
                     double frameTimeoutSeconds = 30);
void destroyLabGrader(LabGrader& grader);

// Renders the program in every state (it replaces the renderers' programs) and grades the frames. Uniforms
// that `bindings` does not fill are given the meaning the program's text and frames support (lab_infer.h).
LabGrade gradeLabProgram(LabGrader& grader, const LabProgram& program, const LabBindings& bindings);

const LabMistakeInfo& info(LabMistake mistake);

} // namespace pl
