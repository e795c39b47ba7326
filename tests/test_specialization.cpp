// Specialized pipelines compile out what a scene does not use; they must draw exactly what the uber pipeline
// does.
#include "render/effects.h"
#include "gpu_fixture.h"
#include "render/renderer.h"
#include "helpers.h"
#include "param_names.h"

#include "../shaders/shared_types.h"
#include "scene/load_scene.h"

#include <array>
#include <filesystem>
#include <cstring>
#include <tuple>

namespace {

using namespace pl;

TEST(Effects, EachSceneHasTheEffectSetItCallsFor) {
    struct Expected {
        const char* scene;
        uint32_t switches, lights;
    };
    const uint32_t lab = PL_EFFECT_POINT | PL_EFFECT_ATTENUATION | PL_EFFECT_ATTENUATION_KC_KL |
                         PL_EFFECT_SPECULAR | PL_EFFECT_AMBIENT;
    const Expected expected[] = {
        // The lab starts with its point light, attenuated by 1 / (1 + d^2); one light is too few for lists.
        {"lab08", lab, 1},
        {"multilight",
         PL_EFFECT_POINT | PL_EFFECT_SPOT | PL_EFFECT_RANGE | PL_EFFECT_ATTENUATION |
             PL_EFFECT_ATTENUATION_KC_KL | PL_EFFECT_SPECULAR | PL_EFFECT_AMBIENT,
         8},
        {"lights256",
         PL_EFFECT_POINT | PL_EFFECT_SPOT | PL_EFFECT_RANGE | PL_EFFECT_ATTENUATION |
             PL_EFFECT_ATTENUATION_KC_KL | PL_EFFECT_SPECULAR | PL_EFFECT_AMBIENT | PL_EFFECT_LIGHT_LISTS,
         256},
        {"materials",
         PL_EFFECT_POINT | PL_EFFECT_DIRECTIONAL | PL_EFFECT_ATTENUATION | PL_EFFECT_ATTENUATION_KC_KL |
             PL_EFFECT_SPECULAR | PL_EFFECT_EMISSIVE | PL_EFFECT_AMBIENT,
         2},
        {"triangle", PL_EFFECT_VERTEX_COLOR | PL_EFFECT_UNLIT, 0},
        {"interpolation",
         PL_EFFECT_POINT | PL_EFFECT_ATTENUATION | PL_EFFECT_ATTENUATION_KC_KL | PL_EFFECT_SPECULAR |
             PL_EFFECT_AMBIENT | PL_EFFECT_VERTEX_COLOR | PL_EFFECT_DOUBLE_SIDED | PL_EFFECT_UNLIT,
         1},
    };
    for (const Expected& e : expected) {
        Effects got = effectsOf(loadScene(test::sourcePath(std::string("scenes/") + e.scene + ".gltf")));
        EXPECT_EQ(got.switches, e.switches) << e.scene << "\n" << describe(got);
        EXPECT_EQ(got.lightCount, e.lights) << e.scene;
    }
}

TEST(Effects, AttenuationOneZeroZeroNeedsNoAttenuationAndDirectionalNeedsNone) {
    Scene s;
    Light l;
    l.attenuation = glm::dvec3(1, 0, 0);
    s.lights = {l};
    EXPECT_EQ(effectsOf(s).switches & PL_EFFECT_ATTENUATION, 0u);
    s.lights[0].attenuation = glm::dvec3(0, 0, 2); // inverse square: kq d^2 alone
    EXPECT_EQ(effectsOf(s).switches & (PL_EFFECT_ATTENUATION | PL_EFFECT_ATTENUATION_KC_KL),
              uint32_t(PL_EFFECT_ATTENUATION));
    s.lights[0].attenuation = glm::dvec3(0, 0.5, 1);
    EXPECT_NE(effectsOf(s).switches & PL_EFFECT_ATTENUATION_KC_KL, 0u);
    s.lights[0].type = LightType::Directional;
    s.lights[0].attenuation = glm::dvec3(0, 0, 1);
    EXPECT_EQ(effectsOf(s).switches, uint32_t(PL_EFFECT_DIRECTIONAL));
}

TEST(Effects, FaceNormalFallbackOnlyWhereAnInterpolatedNormalCanVanish) {
    Scene s;
    s.positions = {glm::dvec3(0), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0)};
    s.indices = {0, 1, 2};
    s.colors.assign(3, glm::dvec3(1));
    auto fallback = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
        s.normals = {a, b, c};
        return (effectsOf(s).switches & PL_EFFECT_NORMAL_FALLBACK) != 0;
    };
    const glm::dvec3 z(0, 0, 1);
    EXPECT_FALSE(fallback(z, z, z));
    EXPECT_FALSE(fallback(z, glm::normalize(glm::dvec3(1, 0, 1)), glm::dvec3(1, 0, 0))); // 90 degrees apart
    EXPECT_TRUE(fallback(glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0), z)); // the midpoint of an edge is 0
    EXPECT_TRUE(fallback(glm::dvec3(0), z, z));                          // a zero normal
    // Short normals 120 degrees apart pass the dot test (-0.18) yet average to 0: only unit ones are safe.
    const double c = std::cos(2.0943951023931953), s3 = std::sin(2.0943951023931953);
    EXPECT_TRUE(fallback(0.6 * glm::dvec3(1, 0, 0), 0.6 * glm::dvec3(c, s3, 0), 0.6 * glm::dvec3(c, -s3, 0)));
    // With MSAA the normal is extrapolated to the pixel center: the fallback stays, whatever the vertices.
    FrameSettings msaa;
    msaa.msaa = 4;
    s.normals = {z, z, z};
    EXPECT_NE(pipelineKey(msaa, effectsOf(s), Interp::Smooth).switches & PL_EFFECT_NORMAL_FALLBACK, 0u);
}

TEST(LightLists, FarLightsAreLeftOutAndNearOnesKept) {
    Scene s = loadScene(test::sourcePath("scenes/lights256.gltf"));
    std::vector<Bounds> bounds = drawBounds(s);
    size_t kept = 0, total = 0;
    for (const Bounds& b : bounds)
        for (const Light& l : s.lights) {
            kept += lightCanReach(l, b);
            ++total;
        }
    // Each 2x2 floor tile or ball sees the few lights of its neighbourhood, not all 256.
    EXPECT_LT(kept, total / 8) << kept << " of " << total;
    EXPECT_GT(kept, bounds.size()) << "every draw keeps some light";
    Bounds unit{glm::dvec3(-1.0), glm::dvec3(1.0), 1.0}; // the unit sphere about the origin
    Light l;
    l.range = 2.0;
    l.position = glm::dvec3(0, 0, 3.0); // 2 from the sphere's surface: the window is 0 there, but only just
    EXPECT_TRUE(lightCanReach(l, unit)) << "no margin for float rounding";
    l.position = glm::dvec3(0, 0, 3.1);
    EXPECT_FALSE(lightCanReach(l, unit));
    l.position = glm::dvec3(0, 0, 0.5); // inside
    EXPECT_TRUE(lightCanReach(l, unit));
    Light spot;
    spot.type = LightType::Spot;
    spot.position = glm::dvec3(0, 0, 5);
    spot.outerCone = 0.1;
    spot.direction = glm::dvec3(0, 0, -1); // at the sphere
    EXPECT_TRUE(lightCanReach(spot, unit));
    spot.direction = glm::dvec3(0, 0, 1); // away from it
    EXPECT_FALSE(lightCanReach(spot, unit));
    Light sun;
    sun.type = LightType::Directional;
    EXPECT_TRUE(lightCanReach(sun, unit));
}

// Floats equal or one unit in the last place apart.
uint32_t ulpDistance(float a, float b) {
    int32_t ia, ib;
    std::memcpy(&ia, &a, 4);
    std::memcpy(&ib, &b, 4);
    if ((ia < 0) != (ib < 0)) return a == b ? 0 : UINT32_MAX;
    return uint32_t(std::abs(int64_t(ia) - int64_t(ib)));
}

class SpecializedModules : public test::Gpu {};

// Two ways of making lab08's frame drew the same bits, and a frame with the lab's sphere in it.
void expectTheSameLitFrame(const GpuFrame& a, const GpuFrame& b) {
    EXPECT_EQ(a.ids, b.ids);
    ASSERT_EQ(a.color.rgb.size(), b.color.rgb.size());
    EXPECT_EQ(std::memcmp(a.color.rgb.data(), b.color.rgb.data(), a.color.rgb.size() * 4), 0);
    size_t lit = 0;
    for (float c : a.color.rgb)
        lit += c > 0.01f;
    EXPECT_GT(lit, a.color.rgb.size() / 10) << "a frame with the lab's sphere in it";
}

using Case = std::tuple<std::string, Interp, Lighting, Specular>;
class SpecializedEqualsUber : public test::Gpu, public ::testing::WithParamInterface<Case> {};

TEST_P(SpecializedEqualsUber, BitForBit) {
    auto [sceneName, interp, lighting, specular] = GetParam();
    Scene scene = loadScene(test::sourcePath("scenes/" + sceneName + ".gltf"));
    FrameSettings settings;
    settings.width = 128;
    settings.height = 96;
    settings.variant = {interp, lighting, specular};
    GpuFrame specialized = render(scene, settings);
    settings.uber = true;
    GpuFrame uber = render(scene, settings);
    ASSERT_EQ(specialized.ids, uber.ids);
    // Skipping a multiply by exactly 1 or an add of exactly 0 changes nothing, so the images are equal bit
    // for bit; the one legitimate difference a driver may introduce is a different fusing of a*b+c (FMA
    // contraction) in the two code shapes, worth at most 1 ULP.
    size_t differing = 0;
    uint32_t worst = 0;
    for (size_t i = 0; i < uber.color.rgb.size(); ++i) {
        uint32_t d = ulpDistance(specialized.color.rgb[i], uber.color.rgb[i]);
        worst = std::max(worst, d);
        differing += d != 0;
    }
    EXPECT_LE(worst, 1u) << differing << " channels differ";
    // A switch is off only where its term is exactly neutral: the same frame with every effect evaluated.
    GpuFrame everything = render(scene, settings, true, true);
    ASSERT_EQ(everything.ids, specialized.ids);
    worst = 0, differing = 0;
    for (size_t i = 0; i < everything.color.rgb.size(); ++i) {
        uint32_t d = ulpDistance(specialized.color.rgb[i], everything.color.rgb[i]);
        worst = std::max(worst, d);
        differing += d != 0;
    }
    EXPECT_LE(worst, 1u) << differing << " channels differ with every effect on";
    // Light lists leave out only lights that add exactly zero: the same image bit for bit without them.
    settings.uber = false;
    GpuFrame unlisted = render(scene, settings, false);
    EXPECT_EQ(unlisted.ids, specialized.ids);
    // Compared as bits: lavapipe's noperspective NaN (docs/interpolation.md) must be the same NaN in both.
    ASSERT_EQ(unlisted.color.rgb.size(), specialized.color.rgb.size());
    EXPECT_EQ(
        std::memcmp(unlisted.color.rgb.data(), specialized.color.rgb.data(), unlisted.color.rgb.size() * 4),
        0);
}

// A specialized pipeline is built from modules with their constants compiled out (specialized_spirv.h), kept
// beside the pipeline cache: the next process reads them instead of specializing again, and draws the same.
TEST_F(SpecializedModules, AreKeptAndReadBackByTheNextRenderer) {
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"));
    FrameSettings settings;
    settings.width = 64;
    settings.height = 48;
    const auto dir = test::tempDir("specialized-modules");
    RendererOptions ro;
    ro.pipelineCachePath = (dir / "pipelines.bin").string();
    auto draw = [&](unsigned& built, unsigned& read) {
        Renderer r;
        createRenderer(r, ctx, scene, ro);
        GpuFrame f = renderFrame(r, scene, settings);
        built = r.library->spirvCache.built;
        read = r.library->spirvCache.read;
        destroyRenderer(r);
        return f;
    };
    unsigned built = 0, read = 0;
    GpuFrame first = draw(built, read);
    EXPECT_EQ(built, 2u) << "the vertex and the fragment stage";
    EXPECT_EQ(read, 0u);
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir / "spirv"))
        files += e.path().extension() == ".spv";
    EXPECT_EQ(files, 2u);
    GpuFrame second = draw(built, read);
    EXPECT_EQ(built, 0u);
    EXPECT_EQ(read, 2u);
    expectTheSameLitFrame(first, second);
    std::filesystem::remove_all(dir);
}

// What render's load thread prepares while the device starts (prepareRenderer) is all its renderer needs: it
// specializes nothing and reads no module itself (the folder is emptied in between), it takes the prepared
// bounds rather than computing its own (planted here twice as wide, which lab08's one light and no blending
// never read), it leaves what it took empty, and its frame is the frame of a renderer that prepared nothing.
TEST_F(SpecializedModules, ARendererMadeWithWhatWasPreparedDoesNotDoItAgain) {
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"));
    FrameSettings settings;
    settings.width = 64;
    settings.height = 48;
    settings.ids = false; // as render draws at a fixed exposure
    const auto dir = test::tempDir("prepared-renderer");
    RendererOptions ro;
    ro.pipelineCachePath = (dir / "pipelines.bin").string();
    auto draw = [&](PreparedRenderer* prepared, unsigned& built, std::vector<Bounds>& bounds) {
        RendererOptions options = ro;
        options.prepared = prepared;
        Renderer r;
        createRenderer(r, ctx, scene, options);
        GpuFrame f = renderFrame(r, scene, settings);
        built = r.library->spirvCache.built + r.library->spirvCache.read;
        bounds = r.bounds;
        destroyRenderer(r);
        return f;
    };
    PreparedRenderer prepared = prepareRenderer(scene, settings, ro);
    ASSERT_EQ(prepared.spirv.built, 2u);
    const std::vector<Bounds> mesh = drawBounds(scene);
    ASSERT_TRUE(prepared.meshPassesDone);
    ASSERT_EQ(prepared.bounds.size(), mesh.size());
    for (Bounds& b : prepared.bounds)
        b.radius *= 2;
    std::filesystem::remove_all(dir / "spirv");
    unsigned modules = 0;
    std::vector<Bounds> bounds;
    GpuFrame ahead = draw(&prepared, modules, bounds);
    EXPECT_EQ(modules, 2u) << "the library holds the two modules";
    EXPECT_FALSE(std::filesystem::exists(dir / "spirv")) << "the renderer specialized modules of its own";
    ASSERT_EQ(bounds.size(), mesh.size());
    for (size_t i = 0; i < mesh.size(); ++i)
        EXPECT_TRUE(bounds[i].lo == mesh[i].lo && bounds[i].hi == mesh[i].hi &&
                    bounds[i].radius == 2 * mesh[i].radius)
            << "draw " << i << ": the renderer computed its bounds again";
    EXPECT_FALSE(prepared.meshPassesDone);
    EXPECT_TRUE(prepared.bounds.empty() && prepared.spirv.modules.empty()) << "left as it was taken";
    GpuFrame alone = draw(nullptr, modules, bounds);
    EXPECT_EQ(modules, 2u);
    expectTheSameLitFrame(ahead, alone);
    std::filesystem::remove_all(dir);
}

// The renderer draws the scene's vertices shared among triangles, through its index buffer, except where a
// vertex normal vanishes. The same scene drawn de-indexed gives the same pixels and the same triangle ids.
class IndexedFrames : public test::Gpu {
  protected:
    struct Drawn {
        GpuFrame frame;
        std::vector<uint8_t> display; // RGBA8
        bool indexed = false;         // drawn through an index buffer
        VkDeviceSize vertexBytes;     // the size of binding 0's buffer
    };
    Drawn draw(const Scene& scene, const FrameSettings& settings, bool deindexed) {
        Renderer r;
        RendererOptions ro;
        ro.pipelineCachePath = test::sharedPipelineCache();
        ro.deindexed = deindexed;
        createRenderer(r, ctx, scene, ro);
        Drawn out{renderFrame(r, scene, settings), displayFrame(r, scene, settings), !r.deindexed,
                  r.vertices.size};
        destroyRenderer(r);
        return out;
    }
    // The same frame as the viewer draws it: RGBA8, no ids, the variant without gl_PrimitiveID where the
    // scene cannot fall back to the face normal.
    std::vector<uint8_t> displayFrame(Renderer& r, const Scene& scene, const FrameSettings& settings) {
        FrameSettings display = settings;
        display.display = true;
        Effects effects = effectsOf(r, scene);
        updateUniforms(r, scene, effects, scene.camera, display);
        VkPipeline pipeline = pipelineFor(r, pipelineKey(display, effects, display.variant.interp));
        RenderTargets t = createTargets(ctx, display);
        submitOnce(ctx, [&](VkCommandBuffer cmd) {
            recordScene(r, cmd, t, display, pipeline);
            recordReadback(cmd, t, false);
        });
        const auto* bytes = static_cast<const uint8_t*>(t.readback.mapped);
        std::vector<uint8_t> rgba(bytes, bytes + size_t(settings.width) * settings.height * 4);
        destroyTargets(ctx, t);
        return rgba;
    }
};

using DisplayCase = std::tuple<std::string, Interp, Lighting>;
class SharedVertices : public IndexedFrames, public ::testing::WithParamInterface<DisplayCase> {};

TEST_P(SharedVertices, DrawTheSamePixelsAndIdsAsDeIndexedOnes) {
    auto [sceneName, interp, lighting] = GetParam();
    Scene scene = loadScene(test::sourcePath("scenes/" + sceneName + ".gltf"));
    FrameSettings settings;
    settings.width = 128;
    settings.height = 96;
    settings.variant.interp = interp;
    settings.variant.lighting = lighting;
    Drawn indexed = draw(scene, settings, false);
    Drawn deIndexed = draw(scene, settings, true);
    const bool vanishing = std::any_of(scene.normals.begin(), scene.normals.end(),
                                       [](const glm::dvec3& n) { return glm::length(n) < 1e-5; });
    EXPECT_EQ(indexed.indexed, !vanishing);
    EXPECT_FALSE(deIndexed.indexed);
    if (indexed.indexed && scene.triangleCount() > 1) { // a lone triangle has nothing to share
        EXPECT_LT(indexed.vertexBytes, deIndexed.vertexBytes) << "no vertex is shared";
    }
    size_t covered = 0;
    for (uint32_t id : deIndexed.frame.ids)
        covered += id != kBackgroundId;
    EXPECT_GT(covered, 0u) << "a frame of background proves nothing";
    EXPECT_TRUE(indexed.frame.ids == deIndexed.frame.ids);
    // Compared as bits: lavapipe's noperspective NaN (docs/interpolation.md) must be the same NaN in both.
    ASSERT_EQ(indexed.frame.color.rgb.size(), deIndexed.frame.color.rgb.size());
    EXPECT_EQ(std::memcmp(indexed.frame.color.rgb.data(), deIndexed.frame.color.rgb.data(),
                          indexed.frame.color.rgb.size() * 4),
              0);
    // Display frames, indexed or not, are the same bytes; and they are the analysis frame's colors to the
    // RGBA8 step, with the same coverage.
    EXPECT_TRUE(indexed.display == deIndexed.display);
    size_t far = 0;
    for (size_t i = 0; i < indexed.frame.ids.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            const float analysis = indexed.frame.color.rgb[3 * i + size_t(k)];
            const float expected = std::isfinite(analysis) ? std::clamp(analysis, 0.0f, 1.0f) * 255.0f
                                   : indexed.frame.ids[i] == kBackgroundId ? 0.0f
                                                                           : -1.0f;
            if (expected >= 0 && std::abs(float(indexed.display[4 * i + size_t(k)]) - expected) > 1.0f) ++far;
        }
    EXPECT_EQ(far, 0u) << "display channels more than one step from the analysis frame";
}

// A display frame of a scene that may fall back to the face normal reads its triangle's, not the first
// triangle's: the flat variant takes the provoking vertex's normal, zero here, for the whole second triangle.
TEST_F(IndexedFrames, DisplayFramesFallBackToTheirOwnTrianglesFaceNormal) {
    Scene scene;
    Material m;
    m.diffuse = glm::dvec3(0.8);
    m.ambient = glm::dvec3(0.0);
    m.specular = glm::dvec3(0.0);
    scene.materials = {m};
    const glm::dvec3 toCamera(0, 0, 1), tilted = glm::normalize(glm::dvec3(0, 1, 1));
    auto add = [&](const std::array<glm::dvec3, 3>& p, const std::array<glm::dvec3, 3>& n) {
        Draw d{0, uint32_t(scene.indices.size()), 3};
        for (int k = 0; k < 3; ++k) {
            scene.indices.push_back(uint32_t(scene.positions.size()));
            scene.positions.push_back(p[size_t(k)]);
            scene.normals.push_back(n[size_t(k)]);
        }
        scene.faceNormals.push_back(glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0])));
        scene.draws.push_back(d);
    };
    // Triangle 0 faces up and away, tilted 45 degrees; triangle 1 faces the camera, its provoking normal
    // zero.
    add({glm::dvec3(-1, -0.9, 0), glm::dvec3(-0.2, -0.9, 0), glm::dvec3(-0.6, -0.5, -0.4)},
        {tilted, tilted, tilted});
    add({glm::dvec3(-0.5, -0.5, 0), glm::dvec3(0.5, -0.5, 0), glm::dvec3(0, 0.5, 0)},
        {glm::dvec3(0), toCamera, toCamera});
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::dvec3(0, 0, -1);
    scene.lights = {l};
    scene.camera.position = glm::dvec3(0, 0, 3);
    scene.camera.yfov = 1.0;
    FrameSettings settings;
    settings.width = settings.height = 64;
    settings.variant.interp = Interp::Flat;
    Drawn drawn = draw(scene, settings, false);
    const size_t center = size_t(settings.height / 2) * settings.width + settings.width / 2;
    ASSERT_EQ(drawn.frame.ids[center], 2u) << "the second triangle covers the center";
    EXPECT_NEAR(drawn.frame.color.rgb[3 * center], 0.8, 1e-5) << "N.L = 1 with its own face normal";
    EXPECT_NEAR(drawn.display[4 * center], 0.8 * 255, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, SharedVertices,
                         ::testing::Combine(::testing::ValuesIn(test::allScenes()),
                                            ::testing::Values(Interp::Smooth, Interp::Flat,
                                                              Interp::NoPerspective),
                                            ::testing::Values(Lighting::Fragment, Lighting::Vertex)),
                         test::ParamName{});

INSTANTIATE_TEST_SUITE_P(Scenes, SpecializedEqualsUber,
                         ::testing::Combine(::testing::ValuesIn(test::allScenes()),
                                            ::testing::Values(Interp::Smooth, Interp::Flat,
                                                              Interp::NoPerspective),
                                            ::testing::Values(Lighting::Fragment, Lighting::Vertex),
                                            ::testing::Values(Specular::Blinn, Specular::Phong)),
                         test::ParamName{});

} // namespace
