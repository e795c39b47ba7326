#include "lab/lab_grade.h"

#include "core/error.h"
#include "scene/scene_defaults.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace pl {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// The center of the draw nearest the light: lab08's sphere, what the diagnostic states place the light
// around.
glm::dvec3 nearestCenter(const Scene& scene, const glm::dvec3& from) {
    glm::dvec3 best = from;
    double bestDistance = INFINITY;
    for (const Draw& d : scene.draws) {
        if (!d.indexCount) continue;
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        for (uint32_t c = d.firstIndex; c < d.firstIndex + d.indexCount; ++c) {
            lo = glm::min(lo, scene.positions[scene.indices[c]]);
            hi = glm::max(hi, scene.positions[scene.indices[c]]);
        }
        glm::dvec3 c = 0.5 * (lo + hi);
        if (glm::length(c - from) < bestDistance) bestDistance = glm::length(c - from), best = c;
    }
    return best;
}

} // namespace

std::vector<LabState> labStates(const Scene& scene, double aspect) {
    const Light* first = nullptr;
    for (const Light& l : scene.lights)
        if (!first && l.type != LightType::Directional) first = &l;
    // The lab has one point light. A scene with none (only directional lights) is graded under phonglab's
    // default key light, a point light placed for its bounds.
    const Light key = defaultLights(scene, scene.camera).front();
    if (!first) {
        warn(scene.path + ": no point or spot light; graded with phonglab's default key light");
        first = &key;
    }
    Light point = *first, spot = *first;
    if (point.type == LightType::Spot) toggleSpot(point);
    if (spot.type == LightType::Point) toggleSpot(spot);
    const LabFrameState base = labFrameState(scene, scene.camera, point, aspect);
    std::vector<LabState> states;
    auto add = [&](const std::string& name, const Light& light, bool diagnostic,
                   std::optional<double> shininess = std::nullopt) {
        LabState s{name, diagnostic, base};
        s.frame.light = light;
        s.frame.shininess = shininess;
        states.push_back(s);
    };
    add("point light", point, false);
    add("spot on", spot, false);
    // As the arrows turn it: 25 degrees away from the camera (lab08: from the floor in front onto the
    // sphere), then 20 to the right.
    Light turned = spot;
    const glm::dvec3 right = scene.camera.rotation[0], forward = -scene.camera.rotation[2];
    turned.direction = glm::normalize(turned.direction + forward * std::tan(25 * kDegree));
    turned.direction = glm::normalize(turned.direction + right * std::tan(20 * kDegree));
    add("spot rotated", turned, false);
    Light wide = spot, narrow = spot;
    wide.outerCone = std::min(spot.outerCone + 15 * kDegree, 85 * kDegree);
    narrow.outerCone = std::max(spot.outerCone - 15 * kDegree, std::min(spot.outerCone, 5 * kDegree));
    wide.innerCone = std::min(wide.innerCone, wide.outerCone);
    narrow.innerCone = std::min(narrow.innerCone, narrow.outerCone);
    add("cut-off widened", wide, false);
    add("cut-off narrowed", narrow, false);
    // Behind the nearest object as the camera sees it, with a broad highlight: only a missing lum gate
    // lights the faces turned away from the light.
    const glm::dvec3 center = nearestCenter(scene, point.position);
    const double reach = std::max(glm::length(point.position - center), 1e-3);
    Light behind = point;
    behind.position = center + forward * (1.2 * reach) + scene.camera.rotation[1] * (0.6 * reach);
    add("light behind, shininess 2", behind, true, 2.0);
    Light moved = point;
    moved.position = point.position + right * (0.8 * reach) - scene.camera.rotation[1] * (0.2 * reach);
    add("point light moved", moved, true);
    return states;
}

LabDifference labDifference(const Image& frame, const Image& reference) {
    LabDifference d;
    const size_t pixels = size_t(frame.width) * frame.height;
    if (frame.width != reference.width || frame.height != reference.height || !pixels) return {1.0, INFINITY};
    size_t off = 0;
    for (size_t p = 0; p < pixels; ++p) {
        bool pixelOff = false;
        for (int k = 0; k < 3; ++k) {
            const double a = frame.rgb[3 * p + size_t(k)], b = reference.rgb[3 * p + size_t(k)];
            const double e = std::isfinite(a) ? std::abs(a - b) : INFINITY;
            d.maxError = std::max(d.maxError, e);
            pixelOff = pixelOff || !(e <= kLabAbsolute + kLabRelative * std::abs(b));
        }
        off += pixelOff;
    }
    d.shareOff = double(off) / double(pixels);
    return d;
}

const LabMistakeInfo& info(LabMistake mistake) {
    for (const LabMistakeInfo& m : labMistakes())
        if (m.mistake == mistake) return m;
    throw Error("no such mistake");
}

void createLabGrader(LabGrader& grader, Context& ctx, const Scene& scene, uint32_t width, uint32_t height,
                     double frameTimeoutSeconds) {
    grader.width = width;
    grader.height = height;
    grader.folderTimeoutSeconds = frameTimeoutSeconds;
    const double aspect = double(width) / double(height);
    auto add = [&](Scene stageScene, std::vector<LabState> states,
                   const LabGeometry* sameGeometry = nullptr) {
        auto stage = std::make_unique<LabGrader::Stage>();
        stage->scene = std::move(stageScene);
        stage->geometry = sameGeometry ? *sameGeometry : labGeometry(stage->scene, width, height);
        stage->states = std::move(states);
        createLabRenderer(stage->renderer, ctx, stage->scene, kColorFormat);
        stage->renderer.frameTimeoutSeconds = frameTimeoutSeconds;
        grader.stages.push_back(std::move(stage));
    };
    std::vector<LabState> states = labStates(scene, aspect);
    if (!scene.spheres.empty()) {
        LabState coarse = states.front();
        coarse.name = "coarse sphere, point light";
        coarse.diagnostic = true;
        add(withTessellatedSpheres(scene, 12), {coarse});
    }
    add(scene, std::move(states));
    std::rotate(grader.stages.begin(), grader.stages.end() - 1, grader.stages.end()); // the lab's first
    // The bonus's scene: the same geometry with constants and intensities that differ per channel, as the
    // lab's example has them (a reddish diffuse against a white specular), so that each RGB term shows apart.
    Scene rgb = scene;
    for (Material& m : rgb.materials) {
        m.emissive = {0.06, 0.02, 0.0};
        m.ambient = {0.3, 0.15, 0.1};
        m.diffuse = {0.8, 0.3, 0.2};
        m.specular = {1.0, 1.0, 1.0};
    }
    std::vector<LabState> bonus;
    for (LabState s : labStates(rgb, aspect))
        if (s.name == "point light" || s.name == "spot on") {
            s.name = "bonus: " + s.name;
            s.frame.light.intensity = {1.0, 0.85, 0.7};
            s.frame.ambient = {0.3, 0.25, 0.35};
            bonus.push_back(s);
        }
    add(std::move(rgb), std::move(bonus), &grader.stages.front()->geometry); // lab08's triangles and camera
    grader.stages.back()->bonus = true;
}

void destroyLabGrader(LabGrader& grader) {
    for (auto& stage : grader.stages)
        destroyLabRenderer(stage->renderer);
    grader.stages.clear();
}

namespace {

std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return text;
}

// The channel where a and b differ most, and by how much (signed: b - a).
double largestChange(const glm::dvec3& a, const glm::dvec3& b) {
    glm::dvec3 d = b - a;
    int k = std::abs(d.x) >= std::abs(d.y) ? (std::abs(d.x) >= std::abs(d.z) ? 0 : 2)
                                           : (std::abs(d.y) >= std::abs(d.z) ? 1 : 2);
    return d[k];
}

// Which term of the reference's formula accounts for the solution's difference at the pixel: the term the
// likeliest mistake changes, when that change is the difference; else a term the solution left out or
// counted twice.
std::string accountFor(const LabWorstPixel& w, const LabPixelTerms* mistaken, const char* mistakeName) {
    const double difference = largestChange(w.reference, w.solution);
    const bool near = std::abs(difference) > 0;
    auto matches = [&](double change) {
        return std::abs(change - difference) <= 0.1 * std::abs(difference) + kLabAbsolute;
    };
    struct Term {
        const char* name;
        glm::dvec3 LabPixelTerms::*value;
    };
    const Term terms[] = {{"emissive", &LabPixelTerms::emissive},
                          {"ambient", &LabPixelTerms::ambient},
                          {"diffuse", &LabPixelTerms::diffuse},
                          {"specular", &LabPixelTerms::specular}};
    const std::string where = w.terms.lum ? "" : " (here N.L = " + number(w.terms.nDotL) + " < 0)";
    if (mistaken && near)
        for (const Term& t : terms) {
            const double change = largestChange(w.terms.*t.value, (*mistaken).*t.value);
            if (std::abs(change) > kLabAbsolute && matches(change))
                return "the difference " + number(difference) + " is the change of the " + t.name +
                       " term that " + mistakeName +
                       " makes: " + number(largestChange({}, w.terms.*t.value)) + " becomes " +
                       number(largestChange({}, (*mistaken).*t.value)) + where;
        }
    if (mistaken && near) {
        const double change =
            largestChange(w.terms.diffuse + w.terms.specular, mistaken->diffuse + mistaken->specular);
        if (std::abs(change) > kLabAbsolute && matches(change))
            return "the difference " + number(difference) +
                   " is the change of the light's diffuse and specular "
                   "terms together that " +
                   mistakeName + " makes: " + number(largestChange({}, w.terms.diffuse + w.terms.specular)) +
                   " becomes " + number(largestChange({}, mistaken->diffuse + mistaken->specular)) + where;
    }
    for (const Term& t : terms) {
        const double value = largestChange({}, w.terms.*t.value);
        if (std::abs(value) <= kLabAbsolute) continue;
        if (matches(-value))
            return "the difference " + number(difference) + " is the " + t.name + " term (" + number(value) +
                   ") left out" + where;
        if (matches(value))
            return "the difference " + number(difference) + " is the " + t.name + " term (" + number(value) +
                   ") counted twice" + where;
    }
    return "";
}

// Whether the pixel shows a surface whose four neighbours show the same triangle: away from silhouettes and
// edges, where the rasterizer and the reference's ray may see different triangles.
bool interior(const LabGeometry& g, uint32_t x, uint32_t y) {
    if (x == 0 || y == 0 || x + 1 >= g.width || y + 1 >= g.height) return false;
    const size_t p = size_t(y) * g.width + x;
    const uint32_t id = g.ids[p];
    return id != kBackgroundId && g.ids[p - 1] == id && g.ids[p + 1] == id && g.ids[p - g.width] == id &&
           g.ids[p + g.width] == id;
}

// The pixel inside a surface furthest from the reference (a non-finite value is the furthest of all),
// explained.
std::optional<LabWorstPixel> worstPixel(const LabStateGrade& g, const LabGrader::Stage& stage,
                                        const LabFrameState& frame, const LabInterpretation& interpretation,
                                        bool rgb) {
    double furthest = -1;
    LabWorstPixel w;
    for (uint32_t y = 0; y < g.frame.height; ++y)
        for (uint32_t x = 0; x < g.frame.width; ++x)
            for (int k = 0; k < 3 && interior(stage.geometry, x, y); ++k) {
                const double a = g.frame.at(x, y)[k], b = g.reference.at(x, y)[k];
                const double e = std::isfinite(a) ? std::abs(a - b) : INFINITY;
                if (e > furthest) {
                    furthest = e;
                    w.x = x;
                    w.y = y;
                }
            }
    if (furthest <= 0) return std::nullopt;
    for (int k = 0; k < 3; ++k) {
        w.solution[k] = g.frame.at(w.x, w.y)[k];
        w.reference[k] = g.reference.at(w.x, w.y)[k];
    }
    w.terms =
        labPixelTerms(stage.scene, stage.geometry, frame, interpretation, w.x, w.y, LabMistake::None, rgb);
    std::optional<LabPixelTerms> mistaken;
    if (g.cause)
        mistaken = labPixelTerms(stage.scene, stage.geometry, frame, interpretation, w.x, w.y, *g.cause, rgb);
    w.accountedBy = accountFor(w, mistaken ? &*mistaken : nullptr, g.cause ? info(*g.cause).name : "");
    return w;
}

} // namespace

LabGrade gradeLabProgram(LabGrader& grader, const LabProgram& program, const LabBindings& bindings) {
    LabGrade grade;
    grade.dir = program.dir;
    if (!program.ok()) {
        grade.errors = program.errors;
        return grade;
    }
    grade.unfilled = unfilledLabUniforms(program, bindings);
    grade.bonus = declaresLabBonus(program, bindings);
    auto graded = [&](const LabGrader::Stage& stage) { return grade.bonus || !stage.bonus; };
    try {
        for (auto& stage : grader.stages)
            if (graded(*stage)) setLabProgram(stage->renderer, program, bindings);
    } catch (const Error& e) {
        grade.errors = std::string(e.what()) + "\n";
        return grade;
    }
    const std::vector<LabInterpretation> interpretations =
        labInterpretations(grader.stages.front()->states.front().frame.light);
    // difference[state][interpretation]: how far each frame is from each allowed reading of the lab.
    struct Drawn {
        const LabGrader::Stage* stage;
        const LabState* state;
    };
    std::vector<Drawn> drawn;
    std::vector<std::vector<LabDifference>> difference;
    std::vector<std::vector<Image>> references;
    size_t stateCount = 0;
    for (auto& stage : grader.stages)
        if (graded(*stage)) stateCount += stage->states.size();
    // A folder's frames together are bounded too: a shader that loops just under the frame limit is stopped
    // as soon as its frames so far, and as many again as are left at the slowest one's pace, would pass it.
    double framesSeconds = 0, slowest = 0;
    for (auto& stage : grader.stages) {
        if (!graded(*stage)) continue;
        for (const LabState& state : stage->states) {
            LabStateGrade g;
            g.state = state.name;
            g.diagnostic = state.diagnostic;
            const auto start = std::chrono::steady_clock::now();
            g.frame = renderLabFrame(stage->renderer, state.frame, grader.width, grader.height);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            framesSeconds += seconds;
            // A stage's first frame pays for the driver's compile of the shader: not a pace to project.
            if (&state != &stage->states.front()) slowest = std::max(slowest, seconds);
            const size_t left = stateCount - drawn.size() - 1;
            if (framesSeconds + slowest * double(left) > grader.folderTimeoutSeconds) {
                char text[160];
                std::snprintf(text, sizeof text,
                              ": its %zu frames would take about %.1f s together, over the --timeout of %g s "
                              "(the slowest took %.2f s)\n",
                              stateCount, framesSeconds + slowest * double(left), grader.folderTimeoutSeconds,
                              slowest);
                grade.errors = program.dir + text;
                grade.states.clear();
                return grade;
            }
            g.nonFinite = countNonFinite(g.frame);
            references.emplace_back();
            difference.emplace_back();
            references.back() = renderLabReferences(stage->scene, stage->geometry, state.frame,
                                                    interpretations, LabMistake::None, grade.bonus);
            for (const Image& reference : references.back())
                difference.back().push_back(labDifference(g.frame, reference));
            drawn.push_back({stage.get(), &state});
            grade.states.push_back(std::move(g));
        }
    }
    const size_t states = drawn.size();
    // The interpretation that passes the most states; ties to the smaller total share off.
    size_t best = 0;
    auto score = [&](size_t i) {
        size_t passed = 0;
        double share = 0;
        for (size_t s = 0; s < states; ++s) {
            passed += labPasses(difference[s][i]);
            share += difference[s][i].shareOff;
        }
        return std::pair{passed, -share};
    };
    for (size_t i = 1; i < interpretations.size(); ++i)
        if (score(i) > score(best)) best = i;
    grade.interpretation = interpretations[best];
    grade.pass = true;
    for (size_t s = 0; s < states; ++s) {
        LabStateGrade& g = grade.states[s];
        g.difference = difference[s][best];
        g.reference = std::move(references[s][best]);
        g.pass = labPasses(g.difference) && g.nonFinite == 0;
        grade.pass = grade.pass && g.pass;
        if (g.pass) continue;
        // The likeliest cause: the mistake whose reference, in any interpretation, the frame is nearest, when
        // it passes against that reference or is at least three times nearer to it than to the correct one.
        double nearest = g.difference.shareOff;
        for (const LabMistakeInfo& m : labMistakes())
            for (const Image& reference :
                 m.bonus && !grade.bonus
                     ? std::vector<Image>{}
                     : renderLabReferences(drawn[s].stage->scene, drawn[s].stage->geometry,
                                           drawn[s].state->frame, interpretations, m.mistake, grade.bonus)) {
                LabDifference d = labDifference(g.frame, reference);
                if (d.shareOff < nearest && (labPasses(d) || 3 * d.shareOff < g.difference.shareOff)) {
                    nearest = d.shareOff;
                    g.cause = m.mistake;
                }
            }
        g.worst = worstPixel(g, *drawn[s].stage, drawn[s].state->frame, grade.interpretation, grade.bonus);
    }
    return grade;
}

} // namespace pl
