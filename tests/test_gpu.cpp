#include "core/error.h"
#include "core/constants.h"
#include "gpu_fixture.h"
#include "helpers.h"
#include "param_names.h"
#include "scene/load_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

namespace {

using namespace pl;

struct Checked {
    DiffStats stats;
    test::Agreement agreement;
    double meanCovered = 0, maxCovered = 0;
};

Checked checkAgainstReference(test::Gpu& fixture, const Scene& scene, const FrameSettings& settings) {
    GpuFrame gpu = fixture.render(scene, settings);
    ReferenceFrame ref = renderReference(scene, settings);
    Checked c;
    c.agreement = test::agreement(gpu, ref);
    c.stats =
        diffImages(test::beyondAllowance(gpu.color, ref), ref.color, test::kGpuTolerance, &c.agreement.mask);
    for (size_t i = 0; i < c.agreement.mask.size(); ++i)
        if (c.agreement.mask[i])
            for (int k = 0; k < 3; ++k) {
                double v = gpu.color.rgb[i * 3 + size_t(k)];
                EXPECT_TRUE(std::isfinite(v));
                c.meanCovered += v / (3.0 * double(c.agreement.covered));
                c.maxCovered = std::max(c.maxCovered, v);
            }
    return c;
}

using GpuRender = test::Gpu;

class EveryScene : public GpuRender, public ::testing::WithParamInterface<std::string> {};

TEST_P(EveryScene, MatchesTheReferenceOnCoveredPixels) {
    Scene scene = loadScene(test::sourcePath("scenes/" + GetParam() + ".gltf"));
    FrameSettings settings;
    settings.width = 200;
    settings.height = 150;
    Checked c = checkAgainstReference(*this, scene, settings);
    // Both renderers see the same geometry: coverage agrees except along edges.
    EXPECT_GT(double(c.agreement.sameCoverage) / double(c.agreement.total), 0.97);
    EXPECT_GT(double(c.agreement.covered) / double(c.agreement.total), 0.15)
        << "too little of the frame is covered";
    // Not a black frame: something is lit.
    EXPECT_GT(c.maxCovered, 0.3);
    EXPECT_GT(c.meanCovered, 0.02);
    EXPECT_LE(c.stats.maxAbs, test::kGpuTolerance)
        << c.stats.over << " of " << c.stats.compared << " pixels over";
    std::printf("%s: %zu of %zu pixels compared, max abs error %.3g, mean %.3g\n", GetParam().c_str(),
                c.stats.compared, c.agreement.total, c.stats.maxAbs, c.stats.meanAbs);
}

INSTANTIATE_TEST_SUITE_P(Scenes, EveryScene, ::testing::ValuesIn(test::kScenes), test::ParamName{});

TEST_F(GpuRender, LabSpotLightsTheFloorUnderItAndNotOutsideTheCone) {
    LoadOptions spot;
    spot.toggleSpots = true; // the lab's spot, as F makes it
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"), spot);
    // Look straight down at the floor point under the light, so the whole cone is in view.
    scene.hasCamera = true;
    scene.camera.position = glm::dvec3(0, 3, 1);
    scene.camera.rotation = glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
    FrameSettings settings;
    settings.width = settings.height = 101;
    GpuFrame f = render(scene, settings);
    // Center pixel: directly under the light, d = 1, N.L = 1, f_att = 1 / (1 + 1): Kd / 2 + ambient +
    // specular.
    double center = f.color.at(50, 50)[0];
    EXPECT_GT(center, 0.5 * 0.5 + 0.25 * 0.5 - 1e-3);
    // Far outside the 30 degree cone (tan 30 * 1 = 0.58 units), only ambient: 0.25 * 0.5.
    EXPECT_NEAR(f.color.at(2, 2)[0], 0.125, 1e-4);
    // Off the cone's centre, where the falloff's shape matters: the lab's formula written out by hand for the
    // floor point each pixel's centre sees (Ka Ia + f_att spot I (Kd N.L + Ks (N.H)^30), spot =
    // ((cos a - cos 30) / (1 - cos 30))^2; the floor's Ka = Kd = Ks = 0.5, Ia = 0.25).
    const double t = std::tan(scene.camera.yfov / 2);
    const glm::dvec3 light(0, 1, 1), eye = scene.camera.position;
    int checked = 0;
    for (int px = 51; px < 101; ++px) {
        const double x = ((px + 0.5) / 101 * 2 - 1) * t, y = (1 - (50 + 0.5) / 101 * 2) * t;
        const glm::dvec3 dir = glm::dvec3(1, 0, 0) * x + glm::dvec3(0, 0, -1) * y - glm::dvec3(0, 1, 0);
        const glm::dvec3 p = eye + dir * (eye.y / -dir.y), n(0, 1, 0);
        const glm::dvec3 toLight = light - p, l = glm::normalize(toLight), v = glm::normalize(eye - p);
        const double cosA = glm::dot(-l, glm::dvec3(0, -1, 0)), cos30 = std::cos(30 * kPi / 180);
        const double s = std::clamp((cosA - cos30) / (1 - cos30), 0.0, 1.0);
        if (s < 0.15 || s > 0.85) continue;
        const double att = 1 / (1 + glm::dot(toLight, toLight));
        const double spec = std::pow(std::max(glm::dot(n, glm::normalize(l + v)), 0.0), 30.0);
        const double want = 0.5 * 0.25 + att * s * s * (0.5 * glm::dot(n, l) + 0.5 * spec);
        EXPECT_NEAR(f.color.at(uint32_t(px), 50)[0], want, test::kGpuTolerance)
            << "pixel " << px << ", falloff " << s;
        ++checked;
    }
    EXPECT_GT(checked, 5) << "too few pixels on the falloff's slope";
}

TEST_F(GpuRender, TriangleIdsAreGlobalAcrossDraws) {
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"));
    FrameSettings settings;
    settings.width = 160;
    settings.height = 120;
    GpuFrame f = render(scene, settings);
    uint32_t maxId = 0;
    for (uint32_t id : f.ids)
        maxId = std::max(maxId, id);
    EXPECT_GT(maxId, scene.draws[3].firstIndex / 3)
        << "the floor (last draw) must carry its global triangle ids";
    EXPECT_LE(maxId, scene.triangleCount());
}

// A frame nothing reads the ids of (render at a fixed exposure) leaves gl_PrimitiveID out: the same color,
// bit for bit, in every scene with textures, blending, and both lighting paths; and no ids read back.
TEST_F(GpuRender, AFrameWithoutIdsHasTheSameColorBitForBit) {
    for (const char* name : {"scenes/lab08.gltf", "scenes/textured.gltf", "scenes/materials.gltf",
                             "scenes/hard/degenerate_geometry.gltf"}) {
        Scene scene = loadScene(test::sourcePath(name));
        for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
            FrameSettings settings;
            settings.width = 160;
            settings.height = 120;
            settings.variant.lighting = lighting;
            GpuFrame withIds = render(scene, settings);
            settings.ids = false;
            GpuFrame without = render(scene, settings);
            EXPECT_TRUE(without.ids.empty()) << name;
            ASSERT_EQ(withIds.color.rgb.size(), without.color.rgb.size());
            EXPECT_EQ(std::memcmp(withIds.color.rgb.data(), without.color.rgb.data(),
                                  withIds.color.rgb.size() * sizeof(float)),
                      0)
                << name << " " << pl::name(lighting);
        }
    }
}

// A CPU device takes its textures in place, linear and mapped (docs/architecture.md, "Memory"); through the
// staging buffers, as a GPU takes them, every texel and so every pixel is the same. The staged run frees each
// image's host levels when told it is uploaded, as `render` does, so a level freed before its copy is read
// after free (ASan); DamagedHelmet's 16 MiB levels go up in bands over both staging buffers.
using TextureUploads = test::Gpu;

TEST_F(TextureUploads, InPlaceDrawWhatStagedTexturesDraw) {
    std::vector<std::string> names = {test::sourcePath("scenes/textured.gltf")};
    for (const char* model :
         {"BoxTextured/BoxTextured.gltf", "TextureTransformTest/TextureTransformTest.gltf",
          "DamagedHelmet/DamagedHelmet.glb"})
        if (auto path = test::sourcePath(std::string("../shared/real-models/") + model);
            std::filesystem::exists(path))
            names.push_back(path);
    for (const std::string& name : names) {
        Scene scene = loadScene(name);
        std::set<const TextureLevels*> images;
        for (const SceneTexture& t : scene.textures)
            images.insert(t.image.get());
        FrameSettings settings;
        settings.width = 200;
        settings.height = 150;
        GpuFrame frames[2];
        for (bool staged : {false, true}) { // in place first: the staged run frees the host's levels
            RendererOptions ro;
            ro.pipelineCachePath = test::sharedPipelineCache();
            ro.stagedTextures = staged;
            std::multiset<const TextureLevels*> released;
            if (staged)
                ro.textureUploaded = [&](const TextureLevels& uploaded) {
                    released.insert(&uploaded);
                    releaseTexture(scene, uploaded);
                };
            Renderer r;
            createRenderer(r, ctx, scene, ro);
            if (staged) { // each image once, and the renderer's white texture
                EXPECT_EQ(released.size(), images.size() + 1) << name;
                for (const TextureLevels* image : images)
                    EXPECT_EQ(released.count(image), 1u) << name;
            }
            ASSERT_FALSE(r.textures.images.empty()) << name;
            const bool inPlace = r.textures.images[0].mapped != nullptr;
            EXPECT_EQ(inPlace, !staged && ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) << name;
            frames[staged] = renderFrame(r, scene, settings);
            destroyRenderer(r);
        }
        ASSERT_EQ(frames[0].color.rgb.size(), frames[1].color.rgb.size());
        EXPECT_EQ(std::memcmp(frames[0].color.rgb.data(), frames[1].color.rgb.data(),
                              frames[0].color.rgb.size() * sizeof(float)),
                  0)
            << name;
        EXPECT_GT(*std::max_element(frames[0].color.rgb.begin(), frames[0].color.rgb.end()), 0.2f) << name;
    }
}

TEST_F(GpuRender, KhronosSampleModelsRenderWithoutValidationMessages) {
    std::filesystem::path samples = test::sourcePath("../shared/gltf-samples");
    if (!std::filesystem::exists(samples)) PL_SKIP_UNLESS_CI(samples << " is absent");
    for (const auto& entry : std::filesystem::recursive_directory_iterator(samples)) {
        if (entry.path().extension() != ".gltf") continue;
        Scene scene = loadScene(entry.path().string());
        FrameSettings settings;
        settings.width = 64;
        settings.height = 48;
        GpuFrame f = render(scene, settings);
        for (float v : f.color.rgb)
            ASSERT_TRUE(std::isfinite(v)) << entry.path();
    }
}

} // namespace
