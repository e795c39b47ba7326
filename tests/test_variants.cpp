// The shading variants of docs/interpolation.md on lavapipe with validation: each against the reference, and
// the properties that define the qualifiers, measured on purpose-built geometry rather than golden images.
#include "core/error.h"
#include "core/constants.h"
#include "gpu_fixture.h"
#include "helpers.h"
#include "param_names.h"
#include "reference/tracer.h"
#include "scene/load_scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <tuple>

namespace {

using namespace pl;
using glm::dvec3;

// ---- every variant matches the reference
// --------------------------------------------------------------------

using VariantCase = std::tuple<std::string, Interp, Lighting, Specular>;
class EveryVariant : public test::Gpu, public ::testing::WithParamInterface<VariantCase> {};

TEST_P(EveryVariant, MatchesTheReferenceOnCoveredPixels) {
    auto [sceneName, interp, lighting, specular] = GetParam();
    Scene scene = loadScene(test::sourcePath("scenes/" + sceneName + ".gltf"));
    FrameSettings settings;
    settings.width = 160;
    settings.height = 120;
    settings.variant = {interp, lighting, specular};
    GpuFrame gpu = render(scene, settings);
    ReferenceFrame ref = renderReference(scene, settings);
    test::Agreement a = test::agreement(gpu, ref);
    DiffStats s = diffImages(test::beyondAllowance(gpu.color, ref), ref.color, test::kGpuTolerance, &a.mask);
    // As EveryScene: the two renderers cover the same pixels but along edges, so that a variant's raster or
    // cull bug cannot drop pixels out of the comparison.
    EXPECT_GT(double(a.sameCoverage) / double(a.total), 0.97);
    EXPECT_GT(double(a.covered) / double(a.total), 0.1);
    EXPECT_LE(s.maxAbs, test::kGpuTolerance) << s.over << " of " << s.compared << " pixels over";
    test::expectLit(gpu, ref, a.mask);
}

INSTANTIATE_TEST_SUITE_P(Scenes, EveryVariant,
                         ::testing::Combine(::testing::ValuesIn(test::kScenes),
                                            ::testing::Values(Interp::Smooth, Interp::Flat,
                                                              Interp::NoPerspective),
                                            ::testing::Values(Lighting::Fragment, Lighting::Vertex),
                                            ::testing::Values(Specular::Blinn, Specular::Phong)),
                         test::ParamName{});

// ---- precision: float16, float32 and float64 lighting arithmetic
// ----------------------------------------------

using Precisions = test::Gpu;

TEST_F(Precisions, EachAgainstTheReferenceInTheOrderOfItsBits) {
    test::Gpu& gpu = *this;
    Scene scene = loadScene(test::sourcePath("scenes/materials.gltf"));
    FrameSettings settings;
    settings.width = 160;
    settings.height = 120;
    ReferenceFrame ref = renderReference(scene, settings);
    double worst[3] = {}, mean[3] = {};
    const Precision precisions[3] = {Precision::Float16, Precision::Float32, Precision::Float64};
    for (int p = 0; p < 3; ++p) {
        if ((p == 0 && !gpu.ctx.shaderFloat16) || (p == 2 && !gpu.ctx.shaderFloat64)) {
            std::printf("%s: not on this device\n", name(precisions[p]));
            continue;
        }
        settings.variant.precision = precisions[p];
        GpuFrame f = gpu.render(scene, settings);
        test::Agreement a = test::agreement(f, ref);
        DiffStats d = diffImages(f.color, ref.color, test::kGpuTolerance, &a.mask);
        worst[p] = d.maxAbs;
        mean[p] = d.meanAbs;
        std::printf("%s: max abs error %.3g, mean %.3g on %zu pixels\n", name(precisions[p]), worst[p],
                    mean[p], a.covered);
    }
    EXPECT_LE(worst[1], test::kGpuTolerance);
    if (gpu.ctx.shaderFloat64) {
        // float64 removes the rounding of the arithmetic, so it is closer on average. Its worst pixel is
        // float32's worst pixel with the same error (2.95e-5 both, at a highlight's edge): what limits it
        // there is common to both, the float varyings and the float pow() that GLSL leaves float64.
        EXPECT_LE(mean[2], mean[1]) << "float64 must be closer on average than float32";
        EXPECT_LE(worst[2], test::kGpuTolerance);
    }
    if (gpu.ctx.shaderFloat16) {
        EXPECT_GT(worst[0], worst[1]) << "float16 should show its 11 bits";
        // x^n carries n times x's relative error: with float16's 2^-11 rounding on each side of N.H, the
        // sharpest highlight (the scene's largest shininess) may be off by n * 2^-10 of its value (about 1
        // here).
        double sharpest = 0;
        for (const Material& m : scene.materials)
            sharpest = std::max(sharpest, m.shininess);
        EXPECT_LT(worst[0], sharpest * std::ldexp(1.0, -10)) << "float16 beyond what its 11 bits explain";
    }
    // What the device lacks was not tested: said so, as ctest's "Skipped", not passed (float32 was checked).
    if (!gpu.ctx.shaderFloat16 || !gpu.ctx.shaderFloat64)
        PL_SKIP_UNLESS_CI("the device lacks float16 or float64 shader arithmetic: only float32 was compared");
}

// float16 pixel by pixel, against a bound from that pixel's own terms (docs/testing.md): a few of float16's
// 2^-11 roundings of everything summed, n times that on the specular terms (x^n carries n times x's relative
// error), and one rounding of a varying. An error that is not rounding, such as a term dropped, exceeds it.
TEST_F(Precisions, Float16WithinEachPixelsOwnTerms) {
    test::Gpu& gpu = *this;
    if (!gpu.ctx.shaderFloat16) PL_SKIP_UNLESS_CI("no float16 shader arithmetic on this device");
    Scene scene = loadScene(test::sourcePath("scenes/materials.gltf"));
    FrameSettings settings;
    settings.width = 160;
    settings.height = 120;
    ReferenceFrame ref = renderReference(scene, settings);
    settings.variant.precision = Precision::Float16;
    GpuFrame f = gpu.render(scene, settings);
    test::Agreement a = test::agreement(f, ref);
    const Tracer tracer(scene, settings, {});
    std::vector<uint32_t> stack;
    size_t checked = 0;
    double worstRatio = 0;
    for (uint32_t y = 0; y < settings.height; ++y)
        for (uint32_t x = 0; x < settings.width; ++x) {
            if (!a.mask[size_t(y) * settings.width + x]) continue;
            PixelExplanation e;
            tracer.trace(x, y, stack, &e);
            if (e.surfaces.size() != 1) continue;
            const SurfaceExplanation& s = e.surfaces.front();
            glm::dvec3 sum = glm::abs(s.emissive) + glm::abs(s.ambient) + glm::abs(s.unlit), specular(0.0);
            for (const LightTerm& t : s.lights) {
                sum += glm::abs(t.diffuse);
                specular += glm::abs(t.specular);
            }
            const double n = scene.materials[s.material].shininess;
            for (int k = 0; k < 3; ++k) {
                const double bound = std::ldexp(sum[k] + specular[k], -8) + n * std::ldexp(specular[k], -9) +
                                     std::ldexp(1.0, -11);
                const double error = std::abs(double(f.color.at(x, y)[k]) - double(ref.color.at(x, y)[k]));
                worstRatio = std::max(worstRatio, error / bound);
                EXPECT_LE(error, bound) << "pixel " << x << "," << y << " channel " << k << ": terms "
                                        << sum[k] << " + specular " << specular[k] << " at shininess " << n;
            }
            ++checked;
        }
    std::printf("float16: %zu pixels, the worst at %.2f of its own bound\n", checked, worstRatio);
    EXPECT_GT(checked, a.covered / 2);
}

// ---- purpose-built scenes
// ------------------------------------------------------------------------------------

Material unlitWhite() {
    Material m;
    m.unlit = true;
    m.doubleSided = true;
    m.diffuse = dvec3(1.0);
    return m;
}

// One triangle per call, attributes given per vertex. Normals face the camera at +Z.
void addTriangle(Scene& s, const dvec3 (&p)[3], const dvec3 (&color)[3], uint32_t material = 0) {
    Draw d;
    d.material = material;
    d.firstIndex = uint32_t(s.indices.size());
    d.indexCount = 3;
    dvec3 face = glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
    for (int k = 0; k < 3; ++k) {
        s.indices.push_back(uint32_t(s.positions.size()));
        s.positions.push_back(p[k]);
        s.normals.push_back(face);
        s.colors.push_back(color[k]);
    }
    s.faceNormals.push_back(face);
    s.draws.push_back(d);
}

Camera lookingDownMinusZ(dvec3 position, bool ortho, double halfHeight = 1.0) {
    Camera c;
    c.position = position;
    c.rotation = glm::dmat3(1.0);
    c.orthographic = ortho;
    c.xmag = c.ymag = halfHeight;
    c.yfov = 2 * std::atan(halfHeight / 1.0);
    c.znear = 0.01;
    c.zfar = 100;
    return c;
}

using Variants = test::Gpu;

TEST_F(Variants, FlatIsConstantPerTriangleAndEqualsTheProvokingVertex) {
    Scene scene = loadScene(test::sourcePath("scenes/interpolation.gltf"));
    FrameSettings settings;
    settings.width = 200;
    settings.height = 150;
    for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
        settings.variant = {Interp::Flat, lighting, Specular::Blinn};
        GpuFrame f = render(scene, settings);
        // Per triangle id, every pixel holds the same color...
        std::map<uint32_t, std::array<float, 3>> first;
        size_t checked = 0;
        for (size_t i = 0; i < f.ids.size(); ++i) {
            if (f.ids[i] == kBackgroundId) continue;
            std::array<float, 3> c = {f.color.rgb[i * 3], f.color.rgb[i * 3 + 1], f.color.rgb[i * 3 + 2]};
            auto [it, inserted] = first.emplace(f.ids[i], c);
            if (!inserted) {
                ASSERT_EQ(it->second, c) << "triangle " << f.ids[i] - 1 << " is not constant";
                ++checked;
            }
        }
        EXPECT_GT(checked, 4000u);
        // ...and that color is the formula at the provoking vertex (position, normal and color of vertex 3t).
        for (const auto& [id, c] : first) {
            uint32_t t = id - 1;
            size_t v = scene.indices[3 * size_t(t)];
            uint32_t drawIndex = 0;
            for (uint32_t d = 0; d < scene.draws.size(); ++d)
                if (3 * size_t(t) >= scene.draws[d].firstIndex) drawIndex = d;
            const Material& m = scene.materials[scene.draws[drawIndex].material];
            dvec3 expected = shadeReference(
                scene, m, {scene.positions[v], scene.normals[v], scene.camera.position, scene.color(v)},
                Specular::Blinn);
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(c[size_t(k)], expected[k], 1e-4) << "triangle " << t;
        }
    }
}

TEST_F(Variants, SmoothEqualsNoperspectiveUnderAnOrthographicCamera) {
    Scene scene = loadScene(test::sourcePath("scenes/interpolation.gltf"));
    // The same scene seen through an orthographic camera: w is 1 everywhere, so the two interpolations agree.
    Camera ortho = scene.camera;
    ortho.orthographic = true;
    ortho.xmag = 4;
    ortho.ymag = 3;
    ortho.znear = 0.01;
    ortho.zfar = 50;
    scene.camera = ortho;
    FrameSettings settings;
    settings.width = 200;
    settings.height = 150;
    for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
        settings.variant = {Interp::Smooth, lighting, Specular::Blinn};
        GpuFrame smooth = render(scene, settings);
        settings.variant.interp = Interp::NoPerspective;
        GpuFrame noperspective = render(scene, settings);
        size_t n = 0;
        std::vector<uint8_t> covered = test::coveredMask(smooth, n);
        ASSERT_GT(n, 3000u);
        DiffStats s = diffImages(smooth.color, noperspective.color, 1.0 / 255.0, &covered);
        EXPECT_LE(s.maxAbs, 1.0 / 255.0);
        EXPECT_EQ(smooth.ids, noperspective.ids);
    }
}

// An edge whose endpoints' clip-space w differ by a factor r: at the edge's screen midpoint, smooth gives
// 1/(1+r) of the way along the attribute, noperspective 0.5.
TEST_F(Variants, EdgeMidpointFollowsPerspectiveOrScreenSpace) {
    for (double r : {2.0, 10.0}) {
        Scene scene;
        scene.materials = {unlitWhite()};
        // A long thin triangle receding from the camera (looking down -Z from the origin): its long edge runs
        // from A at depth 1 to B at depth r, both projecting on the line y = -0.5 (screen rows fixed), x from
        // -0.5 to +0.5.
        dvec3 A(-0.5 * 1.0, -0.5 * 1.0, -1.0), B(0.5 * r, -0.5 * r, -r);
        dvec3 C = A + dvec3(0, 0.6, 0); // the third vertex makes the triangle cover the rows above the edge
        // Color channel red goes 0 -> 1 along A -> B; green marks C.
        addTriangle(scene, {A, B, C}, {dvec3(0, 0, 0), dvec3(1, 0, 0), dvec3(0, 1, 0)});
        scene.camera = lookingDownMinusZ(dvec3(0), false);
        FrameSettings settings;
        settings.width = settings.height = 401; // pixel centers on x = 0 at column 200
        for (Interp interp : {Interp::Smooth, Interp::NoPerspective}) {
            settings.variant = {interp, Lighting::Fragment, Specular::Blinn};
            GpuFrame f = render(scene, settings);
            // The edge is the screen line y_ndc = -0.5, row 300.25; sample the covered pixel just above it at
            // the midpoint column, where the weight of C is tiny and known from the geometry.
            uint32_t x = 200, y = 299;
            ASSERT_NE(f.ids[size_t(y) * settings.width + x], kBackgroundId) << "r = " << r;
            float red = f.color.at(x, y)[0], green = f.color.at(x, y)[1];
            // Remove C's share: along the edge red + green-weighted terms sum as barycentrics; renormalize.
            double alongEdge = red / (1.0 - green);
            ReferenceFrame ref = renderReference(scene, settings);
            double refAlong = ref.color.at(x, y)[0] / (1.0 - ref.color.at(x, y)[1]);
            double expected = interp == Interp::Smooth ? 1.0 / (1.0 + r) : 0.5;
            EXPECT_NEAR(alongEdge, expected, 0.01) << name(interp) << " r = " << r;
            EXPECT_NEAR(refAlong, expected, 0.01) << "reference, " << name(interp) << " r = " << r;
            EXPECT_NEAR(red, ref.color.at(x, y)[0], 1e-4) << name(interp) << " r = " << r;
        }
    }
}

TEST_F(Variants, GouraudLosesTheHighlightBetweenVerticesOfACoarseSphere) {
    Scene scene;
    Material m;
    m.diffuse = dvec3(0.3);
    m.ambient = dvec3(0);
    m.specular = dvec3(1);
    m.shininess = 80;
    scene.materials = {m};
    scene.ambient = dvec3(0);
    // A coarse octahedron-like sphere: 6 rings x 8 segments, radius 1 at the origin, smooth normals.
    const int rings = 6, segments = 8;
    auto at = [&](int ring, int seg) {
        double th = kPi * ring / rings, ph = 2 * kPi * seg / segments;
        return dvec3(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
    };
    Draw d;
    d.firstIndex = 0;
    for (int ring = 0; ring < rings; ++ring)
        for (int seg = 0; seg < segments; ++seg) {
            dvec3 a = at(ring, seg), b = at(ring + 1, seg), c = at(ring, seg + 1), e = at(ring + 1, seg + 1);
            for (auto tri : {std::array<dvec3, 3>{a, b, c}, std::array<dvec3, 3>{c, b, e}}) {
                dvec3 face = glm::cross(tri[1] - tri[0], tri[2] - tri[0]);
                if (glm::length(face) < 1e-12) continue;
                for (const dvec3& p : tri) {
                    scene.indices.push_back(uint32_t(scene.positions.size()));
                    scene.positions.push_back(p);
                    scene.normals.push_back(p);
                    scene.colors.push_back(dvec3(1));
                }
                scene.faceNormals.push_back(glm::normalize(face));
            }
        }
    d.indexCount = uint32_t(scene.indices.size());
    scene.draws = {d};
    // A directional light from the camera's side, aimed so the mirror point falls inside a face, not on a
    // vertex.
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(dvec3(-0.2, -0.15, -1));
    scene.lights = {l};
    scene.camera = lookingDownMinusZ(dvec3(0, 0, 4), false, 0.4);
    FrameSettings settings;
    settings.width = settings.height = 160;
    settings.variant = {Interp::Smooth, Lighting::Fragment, Specular::Blinn};
    GpuFrame phong = render(scene, settings);
    settings.variant.lighting = Lighting::Vertex;
    GpuFrame gouraud = render(scene, settings);
    float peakPhong = 0, peakGouraud = 0;
    for (float v : phong.color.rgb)
        peakPhong = std::max(peakPhong, v);
    for (float v : gouraud.color.rgb)
        peakGouraud = std::max(peakGouraud, v);
    // Per-fragment shading reaches the true peak of the highlight (0.3 N.L + 1 at the mirror point)...
    EXPECT_GT(peakPhong, 1.2f);
    // ...per-vertex shading only what the nearest vertices saw, far below it: the highlight between them is
    // lost.
    double bestVertex = 0;
    for (size_t v = 0; v < scene.positions.size(); ++v)
        bestVertex =
            std::max(bestVertex,
                     shadeReference(scene, m, {scene.positions[v], scene.normals[v], scene.camera.position},
                                    Specular::Blinn)
                         .r);
    // Interpolated colors never exceed the brightest vertex, and here that is far below the true peak.
    EXPECT_LT(peakGouraud, bestVertex + 1e-4);
    EXPECT_GT(peakPhong - peakGouraud, 0.3f) << "phong " << peakPhong << ", gouraud " << peakGouraud;
}

TEST_F(Variants, GouraudEqualsPhongOnAPlaneUnderADirectionalLight) {
    Scene scene;
    Material m;
    m.diffuse = dvec3(0.6, 0.5, 0.4);
    m.ambient = dvec3(0.2);
    m.specular = dvec3(0); // with a directional light and no specular the formula is constant over a plane
    scene.materials = {m};
    addTriangle(scene, {dvec3(-2, 0, 1), dvec3(2, 0, 1), dvec3(0, 0, -6)}, {dvec3(1), dvec3(1), dvec3(1)});
    scene.normals = {dvec3(0, 1, 0), dvec3(0, 1, 0), dvec3(0, 1, 0)};
    scene.faceNormals = {dvec3(0, 1, 0)};
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(dvec3(0.3, -1, -0.2));
    scene.lights = {l};
    Camera cam = lookingDownMinusZ(dvec3(0, 1.5, 2), false);
    cam.rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), -0.4, dvec3(1, 0, 0)));
    scene.camera = cam;
    FrameSettings settings;
    settings.width = settings.height = 120;
    GpuFrame phong = render(scene, settings);
    settings.variant.lighting = Lighting::Vertex;
    GpuFrame gouraud = render(scene, settings);
    size_t n = 0;
    std::vector<uint8_t> covered = test::coveredMask(phong, n);
    ASSERT_GT(n, 2000u);
    DiffStats s = diffImages(phong.color, gouraud.color, 1e-5, &covered);
    EXPECT_LE(s.maxAbs, 1e-5);
    double mean = 0;
    for (size_t i = 0; i < covered.size(); ++i)
        mean += covered[i] ? phong.color.rgb[i * 3] / double(n) : 0.0;
    EXPECT_GT(mean, 0.3) << "the plane must be lit";
}

// ---- noperspective's two paths (docs/interpolation.md)
// ----------------------------------------------------------------

// Where nothing is clipped, smooth q*w over smooth w is the qualifier itself, up to float rounding.
TEST_F(Variants, NoPerspectiveBySmoothEqualsTheQualifierWhereNothingIsClipped) {
    Scene scene = loadScene(test::sourcePath("scenes/interpolation.gltf")); // everything inside the view
    FrameSettings settings;
    settings.width = 160;
    settings.height = 120;
    settings.variant.interp = Interp::NoPerspective;
    for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
        settings.variant.lighting = lighting;
        RendererOptions qualifier, bySmooth;
        qualifier.noperspective = NoPerspectivePath::Qualifier;
        bySmooth.noperspective = NoPerspectivePath::SmoothOverW;
        GpuFrame a = renderWith(scene, settings, qualifier), b = renderWith(scene, settings, bySmooth);
        size_t compared = 0;
        double worst = 0;
        for (size_t i = 0; i < a.ids.size(); ++i) {
            if (a.ids[i] == kBackgroundId || a.ids[i] != b.ids[i]) continue;
            ++compared;
            for (int k = 0; k < 3; ++k)
                worst = std::max(
                    worst, double(std::abs(a.color.rgb[i * 3 + size_t(k)] - b.color.rgb[i * 3 + size_t(k)])));
        }
        EXPECT_GT(compared, size_t(settings.width) * settings.height / 5);
        EXPECT_LE(worst, 1e-5) << name(lighting);
    }
}

// Why Auto carries noperspective by smooth on lavapipe: its own qualifier is wrong on the lab's clipped floor
// (NaN where triangles cross the camera plane, wrong values past the frustum's sides), and the other path is
// right there (EveryVariant). When a lavapipe gets it right, this says so, and Auto can trust the qualifier.
TEST_F(Variants, LavapipesNoPerspectiveQualifierIsWrongOnClippedTriangles) {
    if (!clipsNoPerspectiveWrongly(ctx))
        PL_SKIP_UNLESS_CI(ctx.driverName << " is trusted with the qualifier");
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"));
    FrameSettings settings;
    settings.width = 320;
    settings.height = 240;
    settings.variant = {Interp::NoPerspective, Lighting::Vertex, Specular::Blinn};
    RendererOptions qualifier;
    qualifier.noperspective = NoPerspectivePath::Qualifier;
    qualifier.pipelineCachePath = test::sharedPipelineCache();
    Renderer renderer;
    createRenderer(renderer, ctx, scene, qualifier);
    GpuFrame driver = renderFrame(renderer, scene, settings);
    // The GPU's own last check (the viewer's warning) counts the fragments the CPU finds non-finite.
    EXPECT_EQ(nonFiniteFragments(renderer), countNonFinite(driver.color) / 3);
    destroyRenderer(renderer);
    ReferenceFrame ref = renderReference(scene, settings);
    size_t wrong = 0;
    for (size_t i = 0; i < driver.ids.size(); ++i) {
        if (driver.ids[i] == kBackgroundId || driver.ids[i] != ref.ids[i]) continue;
        for (int k = 0; k < 3; ++k) {
            double g = driver.color.rgb[i * 3 + size_t(k)], r = ref.color.rgb[i * 3 + size_t(k)];
            if (!(std::abs(g - r) <= test::kGpuTolerance)) {
                ++wrong;
                break;
            }
        }
    }
    EXPECT_GT(countNonFinite(driver.color), 0u) << "no NaN from the qualifier any more";
    EXPECT_GT(wrong, 100u) << "the qualifier matches the reference: this lavapipe clips noperspective right";
}

} // namespace
