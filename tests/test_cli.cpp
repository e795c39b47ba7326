// The phonglab command as a user runs it: exit codes, one-line errors, and nothing half-written.
#include "bad_scenes.h"
#include "helpers.h"
#include "core/image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <sstream>

namespace {

std::string q(const std::filesystem::path& p) {
    return "'" + p.string() + "'";
}

TEST(Cli, RenderWritesThePngAndPrintsItsPath) {
    auto dir = test::tempDir("cli-render");
    auto png = dir / "lab08.png", pfm = dir / "lab08.pfm";
    auto r = test::runPhonglab("render " + q(test::sourcePath("scenes/lab08.gltf")) +
                                   " --size 160x120 --out " + q(png) + " --float " + q(pfm) + " --validation",
                               dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out, png.string() + "\n");
    EXPECT_EQ(r.err, "");
    pl::Image img = pl::readImage(png.string());
    EXPECT_EQ(img.width, 160u);
    EXPECT_EQ(img.height, 120u);
    float brightest = 0;
    for (float v : img.rgb)
        brightest = std::max(brightest, v);
    EXPECT_GT(brightest, 0.5f) << "a black frame";
    pl::Image f = pl::readImage(pfm.string());
    // The PNG is the quantized PFM.
    for (size_t i = 0; i < img.rgb.size(); ++i)
        ASSERT_EQ(pl::quantize(f.rgb[i], false) / 255.0f, img.rgb[i]);
}

// The lab's two frames: lab08 opens with its point light, and --toggle-spot starts it as F makes it, the spot
// straight down. The point light lights the sphere (its highlight nearly white) and the floor far from the
// light; the spot leaves both to the ambient term, 0.125, but for the patch under it.
TEST(Cli, Lab08StartsWithThePointLightAndTogglesToTheSpot) {
    auto dir = test::tempDir("cli-lab-states");
    auto point = dir / "point.png", spot = dir / "spot.png";
    std::string lab = q(test::sourcePath("scenes/lab08.gltf"));
    ASSERT_EQ(test::runPhonglab("render " + lab + " --size 160x90 --out " + q(point), dir).status, 0);
    auto r = test::runPhonglab("render " + lab + " --size 160x90 --toggle-spot --out " + q(spot), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    pl::Image p = pl::readImage(point.string()), s = pl::readImage(spot.string());
    auto red = [](const pl::Image& img, uint32_t x, uint32_t y) { return img.at(x, y)[0]; };
    float sphereHighlight = 0;
    for (uint32_t y = 20; y < 50; ++y)
        for (uint32_t x = 60; x < 100; ++x)
            sphereHighlight = std::max(sphereHighlight, red(p, x, y));
    EXPECT_GT(sphereHighlight, 0.9f) << "the point light's highlight on the sphere";
    EXPECT_NEAR(red(s, 80, 35), 0.125f, 1.0f / 255) << "the sphere's center under the spot: ambient only";
    EXPECT_GT(red(p, 45, 75), red(s, 45, 75) + 0.05f) << "the floor left of the sphere, outside the cone";
    float spotPatch = 0;
    for (uint32_t x = 60; x < 100; ++x)
        spotPatch = std::max(spotPatch, red(s, x, 89));
    EXPECT_GT(spotPatch, 0.3f) << "the spot's patch at the bottom edge";
}

// The last check on every frame: NaN never reaches a file. Lavapipe's own noperspective qualifier makes some
// on the lab's clipped floor, so asking for it shows the check (Auto's path has none).
TEST(Cli, AFrameWithNaNIsAnErrorAndNothingIsWritten) {
    auto dir = test::tempDir("cli-nan");
    auto png = dir / "np.png";
    std::string lab = q(test::sourcePath("scenes/lab08.gltf"));
    std::string args = " --size 320x240 --interp noperspective --lighting vertex --out " + q(png);
    auto info = test::runPhonglab("info", dir);
    if (info.out.find("noperspective: carried by smooth") == std::string::npos)
        PL_SKIP_UNLESS_CI("not lavapipe");
    auto r = test::runPhonglab("render " + lab + args + " --noperspective-path qualifier", dir);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("channel values are not finite (NaN or infinity); nothing is written"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(png));
    auto fine = test::runPhonglab("render " + lab + args, dir);
    EXPECT_EQ(fine.status, 0) << fine.err;
    ASSERT_TRUE(std::filesystem::exists(png));
    // And the frame it writes is the lab's frame in that variant: the reference's, to an RGBA8 step.
    auto ref = test::runPhonglab("reference " + lab +
                                     " --size 320x240 --interp noperspective --lighting vertex "
                                     "--float " +
                                     q(dir / "ref.pfm"),
                                 dir);
    ASSERT_EQ(ref.status, 0) << ref.err;
    auto d = test::runPhonglab(
        "diff " + q(png) + " " + q(dir / "ref.pfm") + " --max-diff 0.003 --max-pixels 300", dir);
    EXPECT_EQ(d.status, 0) << d.out << d.err;
}

// A device without geometryShader (MoltenVK's case, here pretended by PHONGLAB_WITHOUT_FEATURES): created
// without it, so that the validation layer fails any frame that still reads gl_PrimitiveID. render draws the
// same bytes; a frame that needs ids is one line naming the feature; info says what is missing and what for.
TEST(Cli, ADeviceWithoutGeometryShaderDrawsTheFramesThatNeedNoIds) {
    auto dir = test::tempDir("cli-no-geometry-shader");
    std::string lab = q(test::sourcePath("scenes/lab08.gltf"));
    auto with = dir / "with.pfm", without = dir / "without.pfm";
    ASSERT_EQ(
        test::runPhonglab("render " + lab + " --size 160x120 --validation --float " + q(with), dir).status,
        0);
    setenv("PHONGLAB_WITHOUT_FEATURES", "geometryShader", 1);
    auto info = test::runPhonglab("info --validation", dir);
    auto r = test::runPhonglab("render " + lab + " --size 160x120 --validation --float " + q(without), dir);
    auto exposed = test::runPhonglab(
        "render " + lab + " --size 160x120 --validation --exposure 1 --out " + q(dir / "exposed.png"), dir);
    unsetenv("PHONGLAB_WITHOUT_FEATURES");
    EXPECT_EQ(info.status, 0) << info.err;
    EXPECT_NE(info.out.find("features lacking:\n  geometryShader: no triangle ids (render --exposure"),
              std::string::npos)
        << info.out;
    EXPECT_EQ(info.out.find("geometryShader (gl_PrimitiveID"), std::string::npos) << info.out;
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(test::readFile(with), test::readFile(without));
    EXPECT_EQ(exposed.status, 1) << exposed.err;
    EXPECT_NE(exposed.err.find("lacks geometryShader: this frame needs triangle ids"), std::string::npos)
        << exposed.err;
    EXPECT_EQ(std::count(exposed.err.begin(), exposed.err.end(), '\n'), 1) << exposed.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "exposed.png"));
}

// Many scenes in one process: each written as DIR/<scene>.png (and .pfm), equal to its own `render`; a bad
// one fails alone with its line, and the status is 1 at the end.
TEST(Cli, RenderOutDirWritesEverySceneAndFailsTheBadOneAlone) {
    auto dir = test::tempDir("cli-out-dir");
    auto out = dir / "frames";
    std::filesystem::create_directories(out);
    test::writeFile(dir / "broken.gltf", "{ not json");
    std::string lab = q(test::sourcePath("scenes/lab08.gltf")),
                tri = q(test::sourcePath("scenes/triangle.gltf"));
    auto r = test::runPhonglab("render " + lab + " " + q(dir / "broken.gltf") + " " + tri +
                                   " --size 64x48 --out-dir " + q(out) + " --float",
                               dir);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("broken.gltf: JSON: is not valid JSON"), std::string::npos) << r.err;
    EXPECT_EQ(r.out, (out / "lab08.png").string() + "\n" + (out / "triangle.png").string() + "\n");
    for (const char* f : {"lab08.png", "lab08.pfm", "triangle.png", "triangle.pfm"})
        EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
    EXPECT_FALSE(std::filesystem::exists(out / "broken.png"));
    auto single = dir / "single.png";
    ASSERT_EQ(test::runPhonglab("render " + lab + " --size 64x48 --out " + q(single), dir).status, 0);
    EXPECT_EQ(test::readFile(single), test::readFile(out / "lab08.png"))
        << "one process for many changes no pixel";
    // Two scenes that would write the same file are bad usage, before anything is rendered.
    auto twice = test::runPhonglab("render " + lab + " " + lab + " --out-dir " + q(out), dir);
    EXPECT_EQ(twice.status, 2) << twice.err;
}

// --out-dir makes its folder, parents too, as --out makes its file; a file in its place stays an error.
TEST(Cli, RenderOutDirMakesAMissingFolder) {
    auto dir = test::tempDir("cli-out-dir-new");
    auto out = dir / "new" / "frames";
    std::string lab = q(test::sourcePath("scenes/lab08.gltf"));
    auto r = test::runPhonglab("render " + lab + " --size 64x48 --out-dir " + q(out), dir);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(out / "lab08.png"));
    auto single = dir / "single.png";
    ASSERT_EQ(test::runPhonglab("render " + lab + " --size 64x48 --out " + q(single), dir).status, 0);
    EXPECT_EQ(test::readFile(single), test::readFile(out / "lab08.png"));
    test::writeFile(dir / "a-file", "x");
    auto clash = test::runPhonglab("render " + lab + " --size 64x48 --out-dir " + q(dir / "a-file"), dir);
    EXPECT_EQ(clash.status, 1);
    EXPECT_EQ(clash.err, "phonglab: " + (dir / "a-file").string() +
                             ": --out-dir names something that is not a folder\n");
}

TEST(Cli, EveryRejectedSceneFailsWithOneLineAndWritesNothing) {
    auto dir = test::tempDir("cli-reject");
    for (const test::BadScene& bad : test::badScenes()) {
        nlohmann::json d = test::validGltf();
        bad.edit(d);
        auto scene = dir / "bad.gltf", png = dir / "out.png", pfm = dir / "out.pfm";
        test::writeFile(scene, d.dump());
        auto r = test::runPhonglab(
            "render " + q(scene) + " --size 32x32 --out " + q(png) + " --float " + q(pfm), dir);
        EXPECT_EQ(r.status, 1) << bad.rule;
        EXPECT_EQ(r.err.rfind("phonglab: " + scene.string() + ": ", 0), 0u) << bad.rule << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad.rule << ": " << r.err;
        EXPECT_NE(r.err.find(bad.element), std::string::npos) << bad.rule << ": " << r.err;
        EXPECT_FALSE(std::filesystem::exists(png)) << bad.rule;
        EXPECT_FALSE(std::filesystem::exists(pfm)) << bad.rule;
        EXPECT_EQ(r.out, "") << bad.rule;
    }
}

TEST(Cli, BadUsageExitsTwo) {
    auto dir = test::tempDir("cli-usage");
    std::string scene = q(test::sourcePath("scenes/triangle.gltf"));
    for (std::string args : std::vector<std::string>{
             "", "nonsense", "render", "render " + scene, "render " + scene + " --out x.png --size 0x5",
             "render " + scene + " --out x.png --interp wobbly", "render " + scene + " --frobnicate",
             "diff onlyone.png", "render " + scene + " --out x.png --camera one",
             "view " + scene + " --frames 0", "reference " + scene + " --float x.pfm --threads 2x"}) {
        auto r = test::runPhonglab(args, dir);
        EXPECT_EQ(r.status, 2) << args << ": " << r.err;
        if (!args.empty()) {
            EXPECT_EQ(r.err.rfind("phonglab: ", 0), 0u) << args << ": " << r.err;
        }
    }
}

TEST(Cli, HelpOnEverySubcommand) {
    auto dir = test::tempDir("cli-help");
    for (const char* cmd : {"render", "compare", "reference", "diff", "info"}) {
        auto r = test::runPhonglab(std::string(cmd) + " --help", dir);
        EXPECT_EQ(r.status, 0) << cmd;
        EXPECT_NE(r.out.find(std::string("usage: phonglab ") + cmd), std::string::npos) << cmd;
    }
    EXPECT_EQ(test::runPhonglab("--help", dir).status, 0);
}

TEST(Cli, DiffPassesEqualImagesAndFailsDifferentOnes) {
    auto dir = test::tempDir("cli-diff");
    pl::Image a(8, 8), b(8, 8);
    b.at(3, 3)[0] = 0.5f;
    b.at(4, 4)[1] = 2.0f / 255.0f;
    pl::writePng((dir / "a.png").string(), a);
    pl::writePng((dir / "b.png").string(), b);
    pl::writePfm((dir / "a.pfm").string(), a);
    pl::writePfm((dir / "b.pfm").string(), b);
    EXPECT_EQ(test::runPhonglab("diff " + q(dir / "a.png") + " " + q(dir / "a.png"), dir).status, 0);
    EXPECT_EQ(
        test::runPhonglab("diff " + q(dir / "a.png") + " " + q(dir / "b.png") + " --max-diff 1x", dir).status,
        2);
    EXPECT_EQ(test::runPhonglab("diff " + q(dir / "a.png") + " " + q(dir / "b.png") + " --max-pixels -1", dir)
                  .status,
              2);
    EXPECT_EQ(test::runPhonglab("diff " + q(dir / "a.png") + " " + q(dir / "b.png"), dir).status, 1);
    // Two pixels differ; one by 2 steps, one by 128.
    EXPECT_EQ(test::runPhonglab("diff " + q(dir / "a.png") + " " + q(dir / "b.png") + " --max-pixels 2", dir)
                  .status,
              0);
    EXPECT_EQ(test::runPhonglab(
                  "diff " + q(dir / "a.png") + " " + q(dir / "b.png") + " --max-diff 2 --max-pixels 1", dir)
                  .status,
              0);
    EXPECT_EQ(test::runPhonglab(
                  "diff " + q(dir / "a.png") + " " + q(dir / "b.png") + " --max-diff 1 --max-pixels 1", dir)
                  .status,
              1);
    EXPECT_EQ(test::runPhonglab("diff " + q(dir / "a.pfm") + " " + q(dir / "b.pfm") + " --max-diff 0.6", dir)
                  .status,
              0);
    EXPECT_EQ(test::runPhonglab("diff " + q(dir / "a.pfm") + " " + q(dir / "b.pfm") + " --max-diff 0.4", dir)
                  .status,
              1);
    auto missing = test::runPhonglab("diff " + q(dir / "a.png") + " " + q(dir / "none.png"), dir);
    EXPECT_EQ(missing.status, 1);
    EXPECT_NE(missing.err.find("none.png"), std::string::npos);
}

TEST(Cli, ReferenceWritesAPfmThatMatchesRender) {
    auto dir = test::tempDir("cli-reference");
    std::string scene = q(test::sourcePath("scenes/triangle.gltf"));
    auto ref = test::runPhonglab("reference " + scene + " --size 64x48 --float " + q(dir / "ref.pfm"), dir);
    ASSERT_EQ(ref.status, 0) << ref.err;
    auto gpu = test::runPhonglab("render " + scene + " --size 64x48 --float " + q(dir / "gpu.pfm"), dir);
    ASSERT_EQ(gpu.status, 0) << gpu.err;
    // The unlit triangle: equal everywhere but along its three edges.
    auto d = test::runPhonglab(
        "diff " + q(dir / "ref.pfm") + " " + q(dir / "gpu.pfm") + " --max-diff 0.002 --max-pixels 80", dir);
    EXPECT_EQ(d.status, 0) << d.out << d.err;
}

// The libraries phonglab starts with are minimal-vk's (the Vulkan loader and the C and C++ runtimes, with a
// sanitizer's runtime in its builds), and a frame without a window never loads GLFW
// (tools/phonglab/viewer/glfw_library.h): every library the program starts with joins the dynamic linker's
// global scope, through which each symbol of the driver is looked up (docs/bench.md, "Start-up"). The
// dynamic linker's own log says which libraries the process loaded, and which before the program's start.
TEST(Cli, ARenderStartsWithMinimalVksLibrariesAndLoadsNoWindowLibrary) {
    auto dir = test::tempDir("cli-no-window");
    setenv("LD_DEBUG", "libs", 1);
    auto r = test::runPhonglab("render " + q(test::sourcePath("scenes/lab08.gltf")) + " --size 32x24 --out " +
                                   q(dir / "lab08.png"),
                               dir);
    unsetenv("LD_DEBUG");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("libglfw"), std::string::npos) << "GLFW loaded by a frame without a window";
    const std::regex runtime("lib(c|m|gcc_s|stdc\\+\\+|vulkan|asan|ubsan|lsan|tsan)\\.so\\.\\d+");
    std::istringstream log(r.err);
    std::vector<std::string> atStart; // each library the dynamic linker looked for before the program's start
    for (std::string line; std::getline(log, line) && line.find("initialize program:") == std::string::npos;)
        if (const size_t at = line.find("find library="); at != std::string::npos)
            atStart.push_back(line.substr(at + 13, line.find(" ", at + 13) - at - 13));
    EXPECT_NE(std::find(atStart.begin(), atStart.end(), "libvulkan.so.1"), atStart.end())
        << "no log of the libraries loaded at start";
    for (const std::string& library : atStart)
        EXPECT_TRUE(std::regex_match(library, runtime)) << library << " loaded before the program starts";
}

TEST(Cli, InfoNamesTheChosenDevice) {
    auto dir = test::tempDir("cli-info");
    auto r = test::runPhonglab("info --validation", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("chosen: "), std::string::npos);
    EXPECT_NE(r.out.find("dynamicRendering"), std::string::npos);
    auto none = test::runPhonglab("info --device no-such-device-anywhere", dir);
    EXPECT_EQ(none.status, 1);
    EXPECT_NE(none.err.find("no-such-device-anywhere"), std::string::npos);
}

} // namespace
