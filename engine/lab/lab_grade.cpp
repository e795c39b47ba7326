#include "lab/lab_grade.h"

#include "core/constants.h"
#include "core/error.h"
#include "lab/lab_infer.h"
#include "scene/scene_defaults.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace pl {
namespace {

constexpr double kDegree = kRadiansPerDegree;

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
    const std::string where = w.terms.lum ? "" : " (here N.L = " + labNumber(w.terms.nDotL) + " < 0)";
    if (mistaken && near)
        for (const Term& t : terms) {
            const double change = largestChange(w.terms.*t.value, (*mistaken).*t.value);
            if (std::abs(change) > kLabAbsolute && matches(change))
                return "the difference " + labNumber(difference) + " is the change of the " + t.name +
                       " term that " + mistakeName +
                       " makes: " + labNumber(largestChange({}, w.terms.*t.value)) + " becomes " +
                       labNumber(largestChange({}, (*mistaken).*t.value)) + where;
        }
    if (mistaken && near) {
        const double change =
            largestChange(w.terms.diffuse + w.terms.specular, mistaken->diffuse + mistaken->specular);
        if (std::abs(change) > kLabAbsolute && matches(change))
            return "the difference " + labNumber(difference) +
                   " is the change of the light's diffuse and specular "
                   "terms together that " +
                   mistakeName +
                   " makes: " + labNumber(largestChange({}, w.terms.diffuse + w.terms.specular)) +
                   " becomes " + labNumber(largestChange({}, mistaken->diffuse + mistaken->specular)) + where;
    }
    for (const Term& t : terms) {
        const double value = largestChange({}, w.terms.*t.value);
        if (std::abs(value) <= kLabAbsolute) continue;
        if (matches(-value))
            return "the difference " + labNumber(difference) + " is the " + t.name + " term (" +
                   labNumber(value) + ") left out" + where;
        if (matches(value))
            return "the difference " + labNumber(difference) + " is the " + t.name + " term (" +
                   labNumber(value) + ") counted twice" + where;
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

namespace {

// Two frames the same up to float rounding: the solution ignored what changed between them.
bool sameFrame(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) return false;
    for (size_t i = 0; i < a.rgb.size(); ++i)
        if (!(std::abs(double(a.rgb[i]) - double(b.rgb[i])) <= 1e-5)) return false;
    return true;
}

std::string vec(const glm::dvec3& v) {
    char text[96];
    std::snprintf(text, sizeof text, "(%.3g, %.3g, %.3g)", v.x, v.y, v.z);
    return text;
}

// The least share off of a frame over the interpretations, and whether it passes.
struct Nearest {
    size_t index = 0;
    LabDifference difference{1.0, INFINITY, INFINITY};
};
Nearest nearestOf(const std::vector<LabDifference>& d) {
    Nearest n;
    for (size_t i = 0; i < d.size(); ++i)
        if (d[i].shareOff < n.difference.shareOff ||
            (d[i].shareOff == n.difference.shareOff && d[i].meanError < n.difference.meanError))
            n = {i, d[i]};
    return n;
}

// The meaning of the student's own uniforms (lab_infer.h): the candidates the text suggests, tried on the
// lab's first two states (the point light and the spot), the combination whose frames come nearest the lab's
// in some reading kept. The text's own suggestion is kept unless another is clearly nearer.
std::vector<std::string> inferBindings(LabGrader& grader, const LabProgram& program, LabBindings& bindings,
                                       bool rgb, std::map<std::string, std::string>& unplaced) {
    const std::vector<LabUniformGuess> guesses = guessLabUniforms(program, bindings);
    std::vector<size_t> varied;
    size_t combinations = 1;
    for (size_t i = 0; i < guesses.size(); ++i) {
        if (guesses[i].candidates.empty()) unplaced[guesses[i].uniform] = guesses[i].tried;
        if (guesses[i].candidates.size() > 1 && combinations * guesses[i].candidates.size() <= 64) {
            varied.push_back(i);
            combinations *= guesses[i].candidates.size();
        }
    }
    auto bindingsOf = [&](const std::vector<size_t>& choice) {
        LabBindings b = bindings;
        for (size_t i = 0; i < guesses.size(); ++i)
            if (!guesses[i].candidates.empty())
                b[guesses[i].uniform] = guesses[i].candidates[choice[i]].binding;
        return b;
    };
    std::vector<size_t> choice(guesses.size(), 0);
    bool any = false;
    for (const LabUniformGuess& g : guesses)
        any = any || !g.candidates.empty();
    if (any && combinations > 1) {
        LabGrader::Stage& stage = *grader.stages.front();
        auto score = [&](const LabBindings& b) {
            stage.renderer.bindings = b;
            const LabFrameState& point = stage.states[0].frame;
            const Image pointFrame = renderLabFrame(stage.renderer, point, grader.width, grader.height);
            const LabFit fit =
                rgb ? LabFit{} : fitLabReadings(stage.scene, stage.geometry, point, pointFrame);
            const std::vector<LabInterpretation> readings = labInterpretations(point.light, fit);
            double total = 0;
            bool pass = true;
            for (size_t s = 0; s < std::min<size_t>(2, stage.states.size()); ++s) {
                const Image frame = s == 0 ? pointFrame
                                           : renderLabFrame(stage.renderer, stage.states[s].frame,
                                                            grader.width, grader.height);
                const Nearest n =
                    nearestOf(labReferenceDifferences(stage.scene, stage.geometry, stage.states[s].frame,
                                                      readings, frame, LabMistake::None, rgb));
                total += n.difference.shareOff + n.difference.meanError;
                pass = pass && labPasses(n.difference);
            }
            return std::pair{pass, total};
        };
        const auto [hintPasses, hintScore] = score(bindingsOf(choice));
        if (!hintPasses) {
            std::vector<size_t> best = choice, at(varied.size(), 0);
            double bestScore = hintScore;
            for (size_t n = 1; n < combinations; ++n) {
                for (size_t k = 0; k < varied.size(); ++k) // the next combination, as an odometer turns
                    if (++at[k] < guesses[varied[k]].candidates.size())
                        break;
                    else
                        at[k] = 0;
                std::vector<size_t> c = choice;
                for (size_t k = 0; k < varied.size(); ++k)
                    c[varied[k]] = at[k];
                const auto [passes, value] = score(bindingsOf(c));
                if (passes) {
                    best = c;
                    break;
                }
                if (value < 0.8 * bestScore) bestScore = value, best = c;
            }
            choice = best;
        }
    }
    bindings = bindingsOf(choice);
    std::vector<std::string> inferred;
    for (size_t i = 0; i < guesses.size(); ++i)
        if (!guesses[i].candidates.empty())
            inferred.push_back("`" + guesses[i].uniform + "` = " + guesses[i].candidates[choice[i]].meaning);
    return inferred;
}

// Whether the solution declares lights past the lab's one: an array of a light's quantity, or a binding to an
// extra light.
bool declaresExtraLights(const LabProgram& program, const LabBindings& bindings) {
    for (const LabUniform& u : program.uniforms)
        if (std::optional<LabBinding> b = labBindingOf(u, bindings))
            if (isPerLightQuantity(b->quantity) &&
                (b->light > 0 || (u.arraySize > 1 && b->quantity == LabQuantity::LightPosition)))
                return true;
    return false;
}

struct Graded {
    LabGrader::Stage* stage;
    LabState state;
};

Graded* findState(std::vector<Graded>& drawn, const std::string& name) {
    for (Graded& d : drawn)
        if (d.state.name == name) return &d;
    return nullptr;
}

// How many distinct values the frame takes where the geometry sees a surface (red channel).
size_t distinctValues(const Image& frame, const LabGeometry& g) {
    std::set<float> values;
    for (size_t p = 0; p < size_t(g.width) * g.height && values.size() < 1000; ++p)
        if (g.ids[p] != kBackgroundId) values.insert(frame.rgb[3 * p]);
    return values.size();
}

// A mistake the frames prove without a reference of its own: one that left the frame unchanged when the
// state changed, or light in a few levels only.
void provenByEvidence(LabGrader& grader, std::vector<Graded>& drawn, LabGrade& grade) {
    auto stateGrade = [&](const std::string& name) -> LabStateGrade* {
        for (LabStateGrade& s : grade.states)
            if (s.state == name) return &s;
        return nullptr;
    };
    // What changed between two states, in words, from their lights.
    auto change = [&](const Light& from, const Light& to) {
        char text[160];
        if (to.position != from.position)
            return "the light moved from " + vec(from.position) + " to " + vec(to.position);
        if (to.outerCone != from.outerCone) {
            std::snprintf(text, sizeof text, "the cut-off changed from %.3g to %.3g degrees",
                          from.outerCone / kRadiansPerDegree, to.outerCone / kRadiansPerDegree);
            return std::string(text);
        }
        const double turned = std::acos(std::clamp(glm::dot(from.direction, to.direction), -1.0, 1.0));
        std::snprintf(text, sizeof text, "the spot turned by %.3g degrees", turned / kRadiansPerDegree);
        return std::string(text);
    };
    auto unchanged = [&](const char* changed, const char* base, LabMistake mistake) {
        LabStateGrade* s = stateGrade(changed);
        LabStateGrade* b = stateGrade(base);
        const Graded* from = findState(drawn, base);
        const Graded* to = findState(drawn, changed);
        // Only where the solution is right in the state before the change: then it did not follow it.
        if (!s || !b || !from || !to || s->pass || s->cause || !b->pass || !sameFrame(s->frame, b->frame))
            return;
        s->cause = mistake;
        s->evidence = "your frame here is the same as in \"" + std::string(base) + "\", although " +
                      change(from->state.frame.light, to->state.frame.light);
    };
    unchanged("point light moved", "point light", LabMistake::HardcodedLight);
    unchanged("spot rotated", "spot on", LabMistake::HardcodedDirection);
    unchanged("cut-off widened", "spot on", LabMistake::HardcodedCutoff);
    unchanged("cut-off narrowed", "spot on", LabMistake::HardcodedCutoff);
    const LabStateGrade* pointGrade = stateGrade("point light");
    if (LabStateGrade* s = stateGrade("light behind, shininess 2");
        s && !s->pass && !s->cause && pointGrade && pointGrade->pass)
        if (Graded* d = findState(drawn, s->state)) {
            LabFrameState own = d->state.frame;
            own.shininess.reset();
            const Image frame = renderLabFrame(d->stage->renderer, own, grader.width, grader.height);
            if (sameFrame(frame, s->frame)) {
                s->cause = LabMistake::HardcodedShininess;
                s->evidence =
                    "your frame did not change when material_shininess went from the material's to 2";
            }
        }
    // Toon shading shows in the point light's frame, where the lab's formula takes a value per pixel; a spot
    // state's frame may take few values for other reasons (a cone that misses everything).
    const Graded* pointState = findState(drawn, "point light");
    LabStateGrade* pointFailed = stateGrade("point light");
    if (!pointState || !pointFailed || pointFailed->pass || pointFailed->cause) return;
    const size_t yours = distinctValues(pointFailed->frame, pointState->stage->geometry);
    const size_t labs = distinctValues(pointFailed->reference, pointState->stage->geometry);
    // A few levels, not one per object (that is a frame with no lighting in it at all).
    if (yours < 3 || yours > 16 || labs < 200) return;
    for (size_t i = 0; i < grade.states.size(); ++i) {
        LabStateGrade& s = grade.states[i];
        if (s.pass || s.cause || distinctValues(s.frame, drawn[i].stage->geometry) > 16) continue;
        s.cause = LabMistake::Quantized;
        s.evidence = "in \"point light\" your frame takes " + std::to_string(yours) +
                     " values where the lab's takes " +
                     (labs >= 1000 ? std::string("over 1000") : std::to_string(labs));
    }
}

// The mistake whose reference comes nearest the frame, with the reading it comes nearest in: it passes
// against the frame, or is at least three times nearer than the correct one and at most 2% off.
struct Candidate {
    LabMistake mistake;
    LabInterpretation reading;
};
std::vector<Candidate> nearMistakes(const Graded& d, const LabStateGrade& g,
                                    const std::vector<LabInterpretation>& readings, size_t best,
                                    size_t stateBest, bool rgb) {
    std::vector<LabInterpretation> tried = {readings[best]};
    if (stateBest != best) tried.push_back(readings[stateBest]);
    for (size_t i = 0, n = tried.size(); i < n; ++i) {
        LabInterpretation other = tried[i];
        other.spotAttenuation = !other.spotAttenuation;
        tried.push_back(other);
    }
    const LabGrader::Stage& stage = *d.stage;
    // Every reading a mistake comes near in, the folder's own first: a spot state cannot tell the point
    // light's attenuation forms apart, the states the solution passes can (refuted, below).
    struct Near {
        double share;
        size_t order;
        Candidate candidate;
    };
    std::vector<Near> near;
    for (const LabMistakeInfo& m : labMistakes()) {
        if (!m.reference || (m.bonus && !rgb)) continue;
        // A quick look at one pixel in nine first: a mistake far from the frame there is far from it.
        bool promising = false;
        for (const LabDifference& e : labReferenceDifferences(stage.scene, stage.geometry, d.state.frame,
                                                              tried, g.frame, m.mistake, rgb, 3))
            promising = promising || (e.shareOff < g.difference.shareOff && e.shareOff <= 0.04);
        if (!promising) continue;
        const std::vector<LabDifference> diffs = labReferenceDifferences(
            stage.scene, stage.geometry, d.state.frame, tried, g.frame, m.mistake, rgb);
        for (size_t i = 0; i < diffs.size(); ++i) {
            const LabDifference& e = diffs[i];
            if (e.shareOff < g.difference.shareOff &&
                (labPasses(e) || (3 * e.shareOff < g.difference.shareOff && e.shareOff <= 0.02)))
                near.push_back({e.shareOff, near.size(), Candidate{m.mistake, tried[i]}});
        }
    }
    std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) {
        return a.share != b.share ? a.share < b.share : a.order < b.order;
    });
    std::vector<Candidate> out;
    for (const Near& n : near)
        out.push_back(n.candidate);
    return out;
}

// A mistake the solution does not make: in a state it passes, the mistake would have shown (its frame there
// is not what the mistake gives).
bool refuted(const Candidate& c, const std::vector<Graded>& drawn, const LabGrade& grade) {
    for (size_t p = 0; p < drawn.size(); ++p) {
        const LabStateGrade& s = grade.states[p];
        if (!s.pass) continue;
        const std::vector<LabDifference> d =
            labReferenceDifferences(drawn[p].stage->scene, drawn[p].stage->geometry, drawn[p].state.frame,
                                    {c.reading}, s.frame, c.mistake, grade.bonus);
        if (!labPasses(d.front())) return true;
    }
    return false;
}

// The proof: at nearly every pixel where the frame is off the correct reference, it is what the mistake
// gives. Sets the state's cause and what was seen; false (nothing set) where the frame does not show it.
bool proveMistake(const Graded& d, LabStateGrade& g, const Candidate& c, bool rgb) {
    const LabGrader::Stage& stage = *d.stage;
    const Image mistaken =
        renderLabReference(stage.scene, stage.geometry, d.state.frame, c.reading, c.mistake, rgb);
    size_t off = 0, explained = 0, behind = 0;
    for (size_t p = 0; p < size_t(g.frame.width) * g.frame.height; ++p) {
        bool offHere = false, mistakeHere = true;
        for (int k = 0; k < 3; ++k) {
            const size_t i = 3 * p + size_t(k);
            offHere = offHere || labChannelOff(g.frame.rgb[i], g.reference.rgb[i]);
            mistakeHere = mistakeHere && !labChannelOff(g.frame.rgb[i], mistaken.rgb[i]);
        }
        if (!offHere) continue;
        ++off;
        if (!mistakeHere) continue;
        ++explained;
        if (c.mistake == LabMistake::NoLumGate) {
            const LabPixelTerms t = labPixelTerms(stage.scene, stage.geometry, d.state.frame, c.reading,
                                                  uint32_t(p % g.frame.width), uint32_t(p / g.frame.width));
            behind += t.hit && !t.lum;
        }
    }
    if (explained < 20 || double(explained) < 0.8 * double(off)) return false;
    g.cause = c.mistake;
    if (c.mistake == LabMistake::NoLumGate)
        g.evidence = "at " + std::to_string(behind) + " pixels where N.L < 0 your frame has a highlight";
    else
        g.evidence = "at " + std::to_string(explained) + " of the " + std::to_string(off) +
                     " pixels where your frame is off, it is what this mistake gives";
    return true;
}

// Which term differs, where no cause is proven: the point light's frame taken apart by states that isolate
// each term (kd = ks = 0: the ambient alone; ks = 0: with the diffuse), against the same states of the lab's.
std::string isolateTerms(LabGrader& grader, Graded& point, const LabStateGrade& pointGrade,
                         const LabInterpretation& reading, bool rgb, size_t& diffuseWhereDark) {
    LabGrader::Stage& stage = *point.stage;
    LabFrameState ambientOnly = point.state.frame, withDiffuse = point.state.frame;
    ambientOnly.kdScale = ambientOnly.ksScale = 0;
    withDiffuse.ksScale = 0;
    const Image fa = renderLabFrame(stage.renderer, ambientOnly, grader.width, grader.height);
    const Image fd = renderLabFrame(stage.renderer, withDiffuse, grader.width, grader.height);
    const Image ra =
        renderLabReference(stage.scene, stage.geometry, ambientOnly, reading, LabMistake::None, rgb);
    const Image rd =
        renderLabReference(stage.scene, stage.geometry, withDiffuse, reading, LabMistake::None, rgb);
    const Image& f = pointGrade.frame;
    const Image& r = pointGrade.reference;
    struct Term {
        const char* name;
        size_t off = 0, litWhereDark = 0, missing = 0;
        std::vector<double> ratios;
    };
    Term terms[3] = {{rgb ? "emissive and ambient" : "ambient"}, {"diffuse"}, {"specular"}};
    size_t hits = 0;
    for (size_t p = 0; p < size_t(f.width) * f.height; ++p) {
        if (stage.geometry.ids[p] == kBackgroundId) continue;
        ++hits;
        for (int k = 0; k < 3; ++k) {
            const size_t i = 3 * p + size_t(k);
            const double yours[3] = {fa.rgb[i], double(fd.rgb[i]) - fa.rgb[i], double(f.rgb[i]) - fd.rgb[i]};
            const double labs[3] = {ra.rgb[i], double(rd.rgb[i]) - ra.rgb[i], double(r.rgb[i]) - rd.rgb[i]};
            for (int t = 0; t < 3; ++t) {
                if (k == 0) terms[t].off += labChannelOff(yours[t], labs[t]);
                if (k != 0) continue;
                if (labs[t] > 0.02 && std::isfinite(yours[t])) terms[t].ratios.push_back(yours[t] / labs[t]);
                if (labs[t] < 1e-4 && yours[t] > 0.01) ++terms[t].litWhereDark;
                if (labs[t] > 0.02 && std::abs(yours[t]) < 1e-4) ++terms[t].missing;
            }
        }
    }
    diffuseWhereDark = terms[1].litWhereDark;
    for (Term& t : terms) {
        if (double(t.off) <= 0.01 * double(hits)) continue;
        std::string text = "the " + std::string(t.name) + " term differs at " + std::to_string(t.off) +
                           " pixels (seen with the others switched off by kd = 0 or ks = 0)";
        if (t.missing > t.ratios.size() / 2 && t.missing > 0)
            return text + ": yours is 0 where the lab's is not";
        if (!t.ratios.empty()) {
            std::nth_element(t.ratios.begin(), t.ratios.begin() + long(t.ratios.size() / 2), t.ratios.end());
            text += ": yours is " + labNumber(t.ratios[t.ratios.size() / 2]) + " times the lab's (median)";
        }
        if (t.litWhereDark > 20)
            text += ", and lit at " + std::to_string(t.litWhereDark) + " pixels where the lab's is 0";
        return text;
    }
    return "";
}

// Where a spot state fails and the point light's terms agree: inside or outside the cone.
std::string spotTerm(const Graded& d, const LabStateGrade& g, const LabInterpretation& reading) {
    size_t inside = 0, outside = 0;
    const LabGrader::Stage& stage = *d.stage;
    for (size_t p = 0; p < size_t(g.frame.width) * g.frame.height; ++p) {
        bool off = false;
        for (int k = 0; k < 3; ++k)
            off = off || labChannelOff(g.frame.rgb[3 * p + size_t(k)], g.reference.rgb[3 * p + size_t(k)]);
        if (!off || stage.geometry.ids[p] == kBackgroundId) continue;
        const LabPixelTerms t = labPixelTerms(stage.scene, stage.geometry, d.state.frame, reading,
                                              uint32_t(p % g.frame.width), uint32_t(p / g.frame.width));
        (t.spot > 0 ? inside : outside) += 1;
    }
    return "the spot term differs: " + std::to_string(inside) + " pixels off inside the cone, " +
           std::to_string(outside) + " outside it";
}

// The states a folder is drawn in: every stage's it is graded on, and two lights where the solution declares
// more than the lab's one.
std::vector<Graded> statesOf(LabGrader& grader, const LabProgram& program, const LabBindings& bindings,
                             bool bonus) {
    std::vector<Graded> drawn;
    for (auto& stage : grader.stages)
        if (bonus || !stage->bonus)
            for (const LabState& state : stage->states)
                drawn.push_back({stage.get(), state});
    if (declaresExtraLights(program, bindings)) {
        Graded two = drawn.front();
        two.state.name = "two lights";
        two.state.diagnostic = true;
        Light second = two.state.frame.light;
        const glm::dvec3 right = grader.stages.front()->scene.camera.rotation[0];
        second.position -= right * 1.6;
        two.state.frame.extraLights = {second};
        drawn.insert(drawn.begin() + 1, two);
    }
    return drawn;
}

// Where nothing is proven, the term that differs; and each failed state's worst pixel.
void describeFailures(LabGrader& grader, std::vector<Graded>& drawn, const LabInterpretation& reading,
                      LabGrade& grade) {
    std::string pointTerms;
    bool isolated = false;
    size_t diffuseWhereDark = 0;
    for (size_t s = 0; s < drawn.size(); ++s) {
        LabStateGrade& g = grade.states[s];
        if (g.pass || g.cause || g.nonFinite) continue;
        if (!isolated) {
            isolated = true;
            if (!grade.states.front().nonFinite)
                pointTerms = isolateTerms(grader, drawn.front(), grade.states.front(), reading, grade.bonus,
                                          diffuseWhereDark);
        }
        const bool spot = drawn[s].state.frame.light.type == LightType::Spot;
        // A diffuse term where the lab's light cannot reach: a light of the solution's own.
        if (!spot && diffuseWhereDark > 200) {
            g.cause = LabMistake::ExtraLight;
            g.evidence = "with ks = 0 your diffuse term is lit at " + std::to_string(diffuseWhereDark) +
                         " pixels the lab's light does not reach (N.L < 0)";
            continue;
        }
        g.term = spot && pointTerms.empty() ? spotTerm(drawn[s], g, reading) : pointTerms;
        if (g.term.empty()) g.term = "no single term of the formula accounts for the difference";
    }
    for (size_t s = 0; s < drawn.size(); ++s) {
        LabStateGrade& g = grade.states[s];
        if (g.pass) continue;
        // A cause proven from evidence has no reference to take the pixel apart with.
        LabStateGrade probe = g;
        if (g.cause && !info(*g.cause).reference) probe.cause.reset();
        g.worst = worstPixel(probe, *drawn[s].stage, drawn[s].state.frame, grade.interpretation, grade.bonus);
    }
}

// The uniforms left unfilled, those inference could not place with what it tried.
std::vector<std::string> unfilledWithReasons(const LabProgram& program, const LabBindings& bindings,
                                             const std::map<std::string, std::string>& unplaced) {
    std::vector<std::string> out;
    for (std::string u : unfilledLabUniforms(program, bindings)) {
        const std::string name = u.substr(0, u.find(' '));
        if (auto why = unplaced.find(name); why != unplaced.end())
            u = name + " (not inferred: " + why->second + "; map it with --uniform " + name + "=QUANTITY)";
        out.push_back(u);
    }
    return out;
}

// Each state's frame of the solution. A folder's frames together are bounded too: a shader that loops just
// under the frame limit is stopped as soon as its frames so far, and as many again as are left at the slowest
// one's pace, would pass it. False (the folder's error set) when they would.
bool drawStates(LabGrader& grader, const LabProgram& program, std::vector<Graded>& drawn, LabGrade& grade) {
    double framesSeconds = 0, slowest = 0;
    for (size_t s = 0; s < drawn.size(); ++s) {
        LabStateGrade g;
        g.state = drawn[s].state.name;
        g.diagnostic = drawn[s].state.diagnostic;
        const auto start = std::chrono::steady_clock::now();
        g.frame = renderLabFrame(drawn[s].stage->renderer, drawn[s].state.frame, grader.width, grader.height);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        framesSeconds += seconds;
        // A stage's first frame pays for the driver's compile of the shader: not a pace to project.
        if (s > 0 && drawn[s].stage == drawn[s - 1].stage) slowest = std::max(slowest, seconds);
        const size_t left = drawn.size() - s - 1;
        if (framesSeconds + slowest * double(left) > grader.folderTimeoutSeconds) {
            char text[160];
            std::snprintf(text, sizeof text,
                          ": its %zu frames would take about %.1f s together, over the --timeout of %g s "
                          "(the slowest took %.2f s)\n",
                          drawn.size(), framesSeconds + slowest * double(left), grader.folderTimeoutSeconds,
                          slowest);
            grade.errors = program.dir + text;
            grade.states.clear();
            return false;
        }
        g.nonFinite = countNonFinite(g.frame);
        grade.states.push_back(std::move(g));
    }
    return true;
}

} // namespace

LabGrade gradeLabProgram(LabGrader& grader, const LabProgram& program, const LabBindings& givenBindings) {
    LabGrade grade;
    grade.dir = program.dir;
    if (!program.ok()) {
        grade.errors = program.errors;
        return grade;
    }
    LabBindings bindings = givenBindings;
    grade.bonus = declaresLabBonus(program, bindings);
    auto graded = [&](const LabGrader::Stage& stage) { return grade.bonus || !stage.bonus; };
    try {
        for (auto& stage : grader.stages)
            if (graded(*stage)) setLabProgram(stage->renderer, program, bindings);
    } catch (const Error& e) {
        grade.errors = std::string(e.what()) + "\n";
        return grade;
    }
    std::map<std::string, std::string> unplaced;
    grade.inferred = inferBindings(grader, program, bindings, grade.bonus, unplaced);
    for (auto& stage : grader.stages)
        stage->renderer.bindings = bindings;
    grade.unfilled = unfilledWithReasons(program, bindings, unplaced);
    std::vector<Graded> drawn = statesOf(grader, program, bindings, grade.bonus);
    if (!drawStates(grader, program, drawn, grade)) return grade;
    // The readings: the lab's, and those the point light's frame shows (the student's own ambient constant
    // and attenuation constants).
    const LabFit fit = grade.bonus ? LabFit{}
                                   : fitLabReadings(drawn.front().stage->scene, drawn.front().stage->geometry,
                                                    drawn.front().state.frame, grade.states.front().frame);
    const std::vector<LabInterpretation> readings = labInterpretations(drawn.front().state.frame.light, fit);
    std::vector<std::vector<LabDifference>> difference;
    for (size_t s = 0; s < drawn.size(); ++s)
        difference.push_back(labReferenceDifferences(drawn[s].stage->scene, drawn[s].stage->geometry,
                                                     drawn[s].state.frame, readings, grade.states[s].frame,
                                                     LabMistake::None, grade.bonus));
    // The interpretation that passes the most states; ties to the smaller total share off.
    size_t best = 0;
    auto score = [&](size_t i) {
        size_t passed = 0;
        double share = 0;
        for (size_t s = 0; s < drawn.size(); ++s) {
            passed += labPasses(difference[s][i]);
            share += difference[s][i].shareOff;
        }
        return std::pair{passed, -share};
    };
    for (size_t i = 1; i < readings.size(); ++i)
        if (score(i) > score(best)) best = i;
    // Each state against the folder's reading.
    auto settle = [&](size_t reading) {
        best = reading;
        grade.interpretation = readings[best];
        grade.pass = true;
        for (size_t s = 0; s < drawn.size(); ++s) {
            LabStateGrade& g = grade.states[s];
            g.difference = difference[s][best];
            g.reference =
                renderLabReference(drawn[s].stage->scene, drawn[s].stage->geometry, drawn[s].state.frame,
                                   readings[best], LabMistake::None, grade.bonus);
            g.pass = labPasses(g.difference) && g.nonFinite == 0;
            grade.pass = grade.pass && g.pass;
        }
    };
    settle(best);
    if (grade.pass) return grade;
    // A cause is named only where the frames prove it (docs/lab-shaders.md, "The likeliest cause").
    provenByEvidence(grader, drawn, grade);
    if (const std::vector<std::string> unwritten = unwrittenVaryings(program); !unwritten.empty())
        for (LabStateGrade& g : grade.states)
            if (!g.pass && !g.cause && !g.nonFinite) {
                g.cause = LabMistake::OutputNotWritten;
                g.evidence = "the vertex shader never writes " + unwritten.front() +
                             ", which the fragment shader reads";
            }
    // The mistakes near each failed state's frame, nearest first; the first that no state the solution
    // passes refutes and that the frame proves is named.
    std::vector<std::vector<Candidate>> candidates(drawn.size());
    std::optional<Candidate> first;
    // Refutation depends only on the mistake, its reading and which states pass: asked once each, again only
    // after the folder's reading (and so its passing states) changed.
    std::vector<std::pair<Candidate, bool>> asked;
    auto isRefuted = [&](const Candidate& c) {
        for (const auto& [seen, answer] : asked)
            if (seen.mistake == c.mistake && seen.reading == c.reading) return answer;
        asked.push_back({c, refuted(c, drawn, grade)});
        return asked.back().second;
    };
    for (size_t s = 0; s < drawn.size(); ++s) {
        const LabStateGrade& g = grade.states[s];
        if (g.pass || g.cause || g.nonFinite) continue;
        candidates[s] =
            nearMistakes(drawn[s], g, readings, best, nearestOf(difference[s]).index, grade.bonus);
        for (size_t i = 0; !first && i < candidates[s].size(); ++i)
            if (!isRefuted(candidates[s][i])) first = candidates[s][i];
    }
    // Where the frames cannot tell two readings apart but a mistake comes nearest in one of them (a wrong
    // spot falloff fails under the spot's attenuation kept and dropped alike), the folder is read as that
    // one.
    if (first) {
        const size_t at =
            size_t(std::find(readings.begin(), readings.end(), first->reading) - readings.begin());
        if (at < readings.size() && at != best && score(at).first == score(best).first) {
            settle(at);
            asked.clear();
        }
    }
    for (size_t s = 0; s < drawn.size(); ++s)
        for (const Candidate& c : candidates[s])
            if (grade.states[s].pass ||
                (!isRefuted(c) && proveMistake(drawn[s], grade.states[s], c, grade.bonus)))
                break;
    describeFailures(grader, drawn, readings[best], grade);
    return grade;
}

} // namespace pl
