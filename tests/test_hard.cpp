// scenes/hard/: each scene names one numerical hazard (see tools/scripts/dev/make_scenes.py for what and
// why). For every one, in every variant, on lavapipe with validation: no NaN or infinity, agreement with the
// reference, continuity under a tiny change of the hazardous parameter, and independence from where in the
// world the scene sits.
#include "gpu_fixture.h"
#include "core/constants.h"
#include "helpers.h"
#include "param_names.h"
#include "reference/tracer.h"
#include "scene/load_scene.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace {

using namespace pl;
using glm::dvec3;

Scene loadHard(const std::string& name) {
    return loadScene(test::sourcePath("scenes/hard/" + name + ".gltf"));
}

// The usual 2e-3, relative where the color itself exceeds 1 (float carries 24 bits, whatever the magnitude).
double allowed(double reference) {
    return test::kGpuTolerance * std::max(1.0, std::abs(reference));
}

// Per channel, the size of each pixel's own terms: its emission, ambient and unlit color, and per light the
// intensity times the attenuation times Kd + Ks, what the light gives where N.L, the spot and the highlight
// are all 1; summed over the surfaces the pixel sees, by their weights. The pixel is at most that (texels and
// vertex colors at most 1), and a float renderer's error a fraction of it whatever its scale.
std::vector<double> termSizes(const Scene& scene, const FrameSettings& settings) {
    const Tracer tracer(scene, settings, {});
    std::vector<uint32_t> stack;
    std::vector<double> out(size_t(settings.width) * settings.height * 3, 0.0);
    for (uint32_t y = 0; y < settings.height; ++y)
        for (uint32_t x = 0; x < settings.width; ++x) {
            PixelExplanation e;
            tracer.trace(x, y, stack, &e);
            dvec3 sum(0.0);
            for (const SurfaceExplanation& s : e.surfaces) {
                const Material& m = scene.materials[s.material];
                dvec3 t = glm::abs(s.emissive) + glm::abs(s.ambient) + glm::abs(s.unlit);
                for (const LightTerm& l : s.lights)
                    t += l.attenuation * glm::abs(scene.lights[l.index].intensity) *
                         (glm::abs(m.diffuse) + glm::abs(m.specular));
                sum += s.weight * t;
            }
            for (int k = 0; k < 3; ++k)
                out[(size_t(y) * settings.width + x) * 3 + size_t(k)] = sum[k];
        }
    return out;
}

// The usual tolerance, and where the pixel's own terms are smaller than 1, the same 2e-3 of those terms:
// there the absolute 2e-3 would let a black pixel pass (docs/hard-cases.md, "A black frame fails").
double allowed(double reference, double terms) {
    return std::min(allowed(reference), test::kGpuTolerance * terms);
}

// Where a light sits within float spacing of a surface, the exact image depends on the last bits of the
// shaded position (the lit term near the light goes as h / d^3 in the light's height h), and no float
// renderer can match the double reference there. For those scenes the test asks for backward stability
// instead: the GPU may differ from the exact image by as much as the exact image changes when the light moves
// by the float spacing of the camera-relative coordinates (1e-6 here), on top of the usual tolerance.
const std::vector<std::string> kIllConditioned = {"light_on_surface", "light_1e4_above_surface",
                                                  "lamp_in_floor", "spot_in_floor"};
constexpr double kPositionSpacing = 1e-6;

std::vector<double> conditioning(const std::string& name, const Scene& scene, const FrameSettings& settings,
                                 const ReferenceFrame& ref) {
    if (std::find(kIllConditioned.begin(), kIllConditioned.end(), name) == kIllConditioned.end())
        return std::vector<double>(ref.color.rgb.size(), 0.0);
    return test::lightMoveSpread(scene, settings, ref, kPositionSpacing);
}

struct Mismatch {
    size_t compared = 0, over = 0;
    double worst = 0; // largest |gpu - ref| / allowed(ref)
};

Mismatch compare(const GpuFrame& gpu, const ReferenceFrame& ref, const std::vector<uint8_t>& mask,
                 const std::vector<double>& spread, const std::vector<double>& terms) {
    Mismatch m;
    for (size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        ++m.compared;
        double pixelWorst = 0;
        for (int k = 0; k < 3; ++k) {
            double r = ref.color.rgb[i * 3 + size_t(k)], g = gpu.color.rgb[i * 3 + size_t(k)];
            double e = std::abs(g - r) / (allowed(r, terms[i * 3 + size_t(k)]) + spread[i * 3 + size_t(k)]);
            pixelWorst = std::max(pixelWorst, std::isfinite(e) ? e : INFINITY);
        }
        m.worst = std::max(m.worst, pixelWorst);
        m.over += pixelWorst > 1.0;
    }
    return m;
}

FrameSettings small(ShadingVariant v) {
    FrameSettings s;
    s.width = 128;
    s.height = 96;
    s.variant = v;
    return s;
}

using Case = std::tuple<std::string, Interp, Lighting, Specular>;
class EveryHardScene : public test::Gpu, public ::testing::WithParamInterface<Case> {};

TEST_P(EveryHardScene, FiniteAndMatchesTheReference) {
    auto [name, interp, lighting, specular] = GetParam();
    Scene scene = loadHard(name);
    FrameSettings settings = small({interp, lighting, specular});
    GpuFrame gpu = render(scene, settings);
    ReferenceFrame ref = renderReference(scene, settings);
    for (size_t i = 0; i < gpu.ids.size(); ++i) {
        for (int k = 0; k < 3; ++k)
            ASSERT_TRUE(std::isfinite(ref.color.rgb[i * 3 + size_t(k)])) << "reference";
        for (int k = 0; k < 3; ++k)
            ASSERT_TRUE(std::isfinite(gpu.color.rgb[i * 3 + size_t(k)]))
                << "pixel " << i % settings.width << "," << i / settings.width;
    }
    test::Agreement a = test::agreement(gpu, ref);
    Mismatch m =
        compare(gpu, ref, a.mask, conditioning(name, scene, settings, ref), termSizes(scene, settings));
    EXPECT_LE(m.worst, 1.0) << m.over << " of " << m.compared << " pixels over";
    EXPECT_GT(double(a.sameCoverage) / double(a.total), 0.95) << "coverage differs";
    test::expectLit(gpu, ref, a.mask);
}

INSTANTIATE_TEST_SUITE_P(Hard, EveryHardScene,
                         ::testing::Combine(::testing::ValuesIn(test::kHardScenes),
                                            ::testing::Values(Interp::Smooth, Interp::Flat,
                                                              Interp::NoPerspective),
                                            ::testing::Values(Lighting::Fragment, Lighting::Vertex),
                                            ::testing::Values(Specular::Blinn, Specular::Phong)),
                         test::ParamName{});

// ---- the lum gate: a light in the plane of a flat surface
// ------------------------------------------------------------
// N.L is exactly 0 on such a surface, and the exact image is uniform; rounding of the interpolated position
// must not switch the specular on and off (docs/lighting.md). Outside a disc of 4 pixels around the light's
// image, where the image is ill-conditioned (EveryHardScene checks it there by backward stability), every
// variant meets the usual tolerance with no allowance at all.
class LumGate : public test::Gpu, public ::testing::WithParamInterface<Case> {};

TEST_P(LumGate, ALightInTheSurfacesPlaneLeavesItClean) {
    auto [name, interp, lighting, specular] = GetParam();
    Scene scene = loadHard(name);
    FrameSettings settings = small({interp, lighting, specular});
    GpuFrame gpu = render(scene, settings);
    ReferenceFrame ref = renderReference(scene, settings);
    test::Agreement a = test::agreement(gpu, ref);
    const double aspect = double(settings.width) / settings.height;
    glm::dvec4 clip = viewProjection(scene.camera, scene.camera.position, aspect) *
                      glm::dvec4(scene.lights[0].position - scene.camera.position, 1.0);
    glm::dvec2 light((clip.x / clip.w * 0.5 + 0.5) * settings.width,
                     (0.5 - clip.y / clip.w * 0.5) * settings.height);
    size_t clear = 0;
    for (size_t i = 0; i < a.mask.size(); ++i) {
        glm::dvec2 pixel(double(i % settings.width) + 0.5, double(i / settings.width) + 0.5);
        if (clip.w > 0 && glm::distance(pixel, light) < 4.0) a.mask[i] = 0;
        clear += a.mask[i];
    }
    Mismatch m =
        compare(gpu, ref, a.mask, std::vector<double>(ref.color.rgb.size(), 0.0), termSizes(scene, settings));
    EXPECT_GT(clear, size_t(settings.width) * settings.height / 3) << "the surface is in view";
    EXPECT_EQ(m.over, 0u) << m.over << " of " << m.compared << " pixels over, worst " << m.worst
                          << "x the tolerance";
}

INSTANTIATE_TEST_SUITE_P(
    Hard, LumGate,
    ::testing::Combine(::testing::Values("lamp_in_floor", "spot_in_floor", "light_in_tilted_plane"),
                       ::testing::Values(Interp::Smooth, Interp::Flat, Interp::NoPerspective),
                       ::testing::Values(Lighting::Fragment, Lighting::Vertex),
                       ::testing::Values(Specular::Blinn, Specular::Phong)),
    test::ParamName{});

// ---- continuity: a tiny change of the hazard changes the GPU image as it changes the exact one
// ----------------

struct Perturbation {
    const char* scene;
    const char* what;
    void (*apply)(Scene&);
};

const Perturbation kPerturbations[] = {
    {"light_on_surface", "light moved 1e-5 off the surface",
     [](Scene& s) { s.lights[0].position.y += 1e-5; }},
    {"light_1e4_above_surface", "light moved by 1e-5", [](Scene& s) { s.lights[0].position.x += 1e-5; }},
    {"half_vector_zero", "light moved by 1e-5", [](Scene& s) { s.lights[0].position += dvec3(1e-5); }},
    {"spot_cutoff_0_5deg", "cut-off widened by 1e-4 degrees",
     [](Scene& s) { s.lights[0].outerCone += 1e-4 * pl::kPi / 180; }},
    {"spot_inner_equals_outer", "inner cone narrowed by 1e-4 degrees",
     [](Scene& s) { s.lights[0].innerCone -= 1e-4 * pl::kPi / 180; }},
    {"spot_cutoff_90deg", "cut-off narrowed by 1e-4 degrees",
     [](Scene& s) { s.lights[0].outerCone -= 1e-4 * pl::kPi / 180; }},
    {"shininess", "shininess 0 -> 1e-5", [](Scene& s) { s.materials[0].shininess = 1e-5; }},
};

class Continuity : public test::Gpu, public ::testing::WithParamInterface<Perturbation> {};

TEST_P(Continuity, NoGuardMakesThePictureJump) {
    const Perturbation& p = GetParam();
    for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
        FrameSettings settings = small({Interp::Smooth, lighting, Specular::Blinn});
        Scene before = loadHard(p.scene), after = before;
        p.apply(after);
        GpuFrame g0 = render(before, settings), g1 = render(after, settings);
        ReferenceFrame r0 = renderReference(before, settings), r1 = renderReference(after, settings);
        std::vector<double> s0 = conditioning(p.scene, before, settings, r0),
                            s1 = conditioning(p.scene, after, settings, r1);
        double worst = 0;
        for (size_t i = 0; i < g0.ids.size(); ++i) {
            if (g0.ids[i] == kBackgroundId || g0.ids[i] != r0.ids[i] || g1.ids[i] != r1.ids[i] ||
                g0.ids[i] != g1.ids[i])
                continue;
            for (int k = 0; k < 3; ++k) {
                size_t c = i * 3 + size_t(k);
                double gpuChange = double(g1.color.rgb[c]) - g0.color.rgb[c];
                double exactChange = double(r1.color.rgb[c]) - r0.color.rgb[c];
                // The GPU's change may differ from the exact change only by the two images' own tolerances.
                double bound = allowed(r0.color.rgb[c]) + allowed(r1.color.rgb[c]) + s0[c] + s1[c];
                worst = std::max(worst, std::abs(gpuChange - exactChange) / bound);
            }
        }
        EXPECT_LE(worst, 1.0) << p.scene << ": " << p.what << " (" << name(lighting) << ")";
    }
}

// What ctest prints beside the name.
void PrintTo(const Perturbation& p, std::ostream* os) {
    *os << p.scene << ", " << p.what;
}

std::string perturbationName(const ::testing::TestParamInfo<Perturbation>& p) {
    return p.param.scene;
}

INSTANTIATE_TEST_SUITE_P(Hard, Continuity, ::testing::ValuesIn(kPerturbations), perturbationName);

// ---- far from the origin: lighting is computed relative to the camera
// --------------------------------------------

class FarFromTheOrigin : public test::Gpu, public ::testing::WithParamInterface<const char*> {};

TEST_P(FarFromTheOrigin, EqualsTheLabAtTheOriginWithin2Of255) {
    Scene origin = loadScene(test::sourcePath("scenes/lab08.gltf"));
    Scene far = loadHard(GetParam());
    for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
        FrameSettings settings = small({Interp::Smooth, lighting, Specular::Blinn});
        settings.width = 160;
        settings.height = 120;
        GpuFrame a = render(origin, settings), b = render(far, settings);
        size_t same = 0, covered = 0;
        double worst = 0;
        for (size_t i = 0; i < a.ids.size(); ++i) {
            same += a.ids[i] == b.ids[i];
            if (a.ids[i] == kBackgroundId || a.ids[i] != b.ids[i]) continue;
            ++covered;
            for (int k = 0; k < 3; ++k) {
                double x = std::clamp(double(a.color.rgb[i * 3 + size_t(k)]), 0.0, 1.0);
                double y = std::clamp(double(b.color.rgb[i * 3 + size_t(k)]), 0.0, 1.0);
                worst = std::max(worst, std::abs(x - y));
            }
        }
        EXPECT_GT(covered, 5000u);
        EXPECT_GT(double(same) / double(a.ids.size()), 0.97) << "the geometry moved on screen";
        EXPECT_LE(worst, 2.0 / 255.0) << GetParam() << " " << name(lighting);
    }
}

INSTANTIATE_TEST_SUITE_P(Hard, FarFromTheOrigin, ::testing::Values("lab08_offset_1e5", "lab08_offset_1e6"),
                         test::ParamName{});

} // namespace
