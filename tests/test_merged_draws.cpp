// Merged draws (docs/architecture.md, "Merged draws"): the renderer records a material's draws as one call
// where they lie next to each other on the device. Its frames, color and ids, must be those of one call per
// scene draw in the scene's order.
#include "core/image.h"
#include "gpu_fixture.h"
#include "helpers.h"
#include "param_names.h"
#include "scene/load_scene.h"

#include <set>
#include <sstream>

namespace {

using namespace pl;

// A floor of quads whose material changes at every quad, as in an architectural OBJ: 14 opaque materials
// (two with textures of their own, one double-sided with its quads facing down) and two translucent panes,
// blended, whose draws alternate with the floor's in the file: glass (d 0.4) over every fifth quad, tint
// (d 0.6) over every seventh, above or below the glass by turns, so that over every 35th quad the two overlap
// and either may be drawn first.
std::filesystem::path writeManyMaterials(const std::filesystem::path& dir, int across, int rows) {
    for (int t = 0; t < 2; ++t) {
        Image checker(4, 4);
        for (size_t p = 0; p < 16; ++p)
            for (size_t k = 0; k < 3; ++k)
                checker.rgb[3 * p + k] = ((p + p / 4) % 2 == 0) == (size_t(t) == k) ? 0.9f : 0.2f;
        writePng((dir / ("checker" + std::to_string(t) + ".png")).string(), checker);
    }
    std::ostringstream mtl, obj;
    for (int m = 0; m < 14; ++m) {
        mtl << "newmtl m" << m << "\nKa 0.1 0.1 0.1\nKd " << 0.2 + 0.05 * m << " " << 0.9 - 0.05 * m << " "
            << (m % 3) * 0.4 << "\nKs 0.3 0.3 0.3\nNs " << 10 + 5 * m << "\n";
        if (m == 3 || m == 8) mtl << "map_Kd checker" << (m == 3 ? 0 : 1) << ".png\n";
    }
    mtl << "newmtl glass\nKd 0.2 0.4 0.9\nd 0.4\nnewmtl tint\nKd 0.9 0.5 0.1\nd 0.6\n";
    test::writeFile(dir / "many.mtl", mtl.str());
    obj << "mtllib many.mtl\nvn 0 1 0\nvn 0 -1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
    int vertices = 0;
    auto quad = [&](double x, double y, double z, bool down) {
        obj << "v " << x << " " << y << " " << z << "\nv " << x + 0.9 << " " << y << " " << z << "\nv "
            << x + 0.9 << " " << y << " " << z + 0.9 << "\nv " << x << " " << y << " " << z + 0.9 << "\n";
        const int v = vertices + 1, n = down ? 2 : 1;
        vertices += 4;
        if (down) // wound the other way: its front faces the floor's underside, drawn double-sided
            obj << "f " << v << "/1/" << n << " " << v + 1 << "/2/" << n << " " << v + 2 << "/3/" << n
                << "\nf " << v << "/1/" << n << " " << v + 2 << "/3/" << n << " " << v + 3 << "/4/" << n
                << "\n";
        else
            obj << "f " << v << "/1/" << n << " " << v + 3 << "/4/" << n << " " << v + 2 << "/3/" << n
                << "\nf " << v << "/1/" << n << " " << v + 2 << "/3/" << n << " " << v + 1 << "/2/" << n
                << "\n";
    };
    for (int q = 0; q < across * rows; ++q) {
        const int m = (q * 5 + q / 7) % 14;
        obj << "usemtl m" << m << "\n";
        quad(q % across, 0.0, q / across, false);
        if (q % 5 == 0) {
            obj << "usemtl glass\n";
            quad(q % across, 0.15, q / across, false);
        }
        if (q % 7 == 0) {
            obj << "usemtl tint\n";
            quad(q % across, q / 7 % 2 ? 0.05 : 0.3, q / across, false);
        }
    }
    test::writeFile(dir / "many.obj", obj.str());
    return dir / "many.obj";
}

struct Drawn {
    GpuFrame frame;
    size_t recorded = 0, recordedOpaque = 0;
};

void expectSameFrame(const GpuFrame& merged, const GpuFrame& separate, const std::string& what) {
    ASSERT_EQ(merged.color.rgb.size(), separate.color.rgb.size());
    size_t colors = 0, ids = 0;
    for (size_t c = 0; c < merged.color.rgb.size(); ++c)
        colors += merged.color.rgb[c] != separate.color.rgb[c];
    for (size_t i = 0; i < merged.ids.size(); ++i)
        ids += merged.ids[i] != separate.ids[i];
    EXPECT_EQ(colors, 0u) << what << ": channels that differ";
    EXPECT_EQ(ids, 0u) << what << ": ids that differ";
}

class MergedDraws : public test::Gpu {
  public:
    Drawn draw(const Scene& scene, const FrameSettings& settings, bool merge, bool deindexed = false) {
        RendererOptions ro;
        ro.pipelineCachePath = test::sharedPipelineCache();
        ro.mergeDraws = merge;
        ro.deindexed = deindexed;
        Renderer r;
        createRenderer(r, ctx, scene, ro);
        Drawn d;
        d.frame = renderFrame(r, scene, settings);
        d.recorded = r.recorded.size();
        for (const Renderer::RecordedDraw& run : r.recorded)
            d.recordedOpaque += !r.draws[run.draw].blend;
        destroyRenderer(r);
        return d;
    }
    // Merged and one call per draw, under both lighting models: the same frame, in no more calls; `check`
    // adds what a case expects of the two.
    template <class Check>
    void expectMergedAsSeparate(const Scene& scene, uint32_t width, uint32_t height, Check check) {
        FrameSettings settings;
        settings.width = width;
        settings.height = height;
        for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex}) {
            settings.variant.lighting = lighting;
            const Drawn merged = draw(scene, settings, true), separate = draw(scene, settings, false);
            EXPECT_LE(merged.recorded, separate.recorded) << name(lighting);
            expectSameFrame(merged.frame, separate.frame, name(lighting));
            check(merged, separate, name(lighting));
        }
    }
};

TEST_F(MergedDraws, ManyMaterialRunsRecordOneCallPerMaterialAndTheSameFrame) {
    const auto dir = test::tempDir("merged-draws");
    LoadOptions lo;
    lo.defaultLights = true;
    const Scene scene = loadScene(writeManyMaterials(dir, 24, 16).string(), lo);
    ASSERT_GT(scene.draws.size(), 400u);
    expectMergedAsSeparate(
        scene, 320, 240, [&](const Drawn& merged, const Drawn& separate, const char* what) {
            EXPECT_EQ(separate.recorded, scene.draws.size()) << what;
            EXPECT_EQ(merged.recordedOpaque, 14u) << what << ": one call per opaque material";
            // The panes merge where they do not overlap on screen: 35 calls for 132, against one each where
            // only draws next to each other in the frame's order merged.
            const size_t blended = separate.recorded - separate.recordedOpaque;
            EXPECT_LE(merged.recorded - merged.recordedOpaque, blended / 3) << what << ": blended calls";
            EXPECT_LT(merged.recorded, scene.draws.size() / 4) << what;
            // Not a blank frame: most of it is the floor, in many triangles and colors.
            std::set<uint32_t> ids(merged.frame.ids.begin(), merged.frame.ids.end());
            EXPECT_GT(ids.size(), 300u) << what;
            std::set<int> reds;
            for (size_t p = 0; p < merged.frame.ids.size(); ++p)
                reds.insert(int(merged.frame.color.rgb[3 * p] * 64));
            EXPECT_GT(reds.size(), 10u) << what;
        });
    FrameSettings settings;
    settings.width = 320;
    settings.height = 240;
    settings.variant.lighting = Lighting::Vertex; // de-indexed: device vertex 3t + k, face normals by it
    expectSameFrame(draw(scene, settings, true, true).frame, draw(scene, settings, false, true).frame,
                    "de-indexed");
}

// The committed scenes of more than one draw: lights256's light lists differ between draws, interpolation's
// materials are double-sided and unlit, textured's bind textures of their own.
class MergedDrawsOfEveryScene : public MergedDraws, public ::testing::WithParamInterface<std::string> {};

TEST_P(MergedDrawsOfEveryScene, DrawTheSameFrameAsOneCallPerDraw) {
    const Scene scene = loadScene(test::sourcePath("scenes/" + GetParam() + ".gltf"));
    if (scene.draws.size() < 2) PL_SKIP_UNLESS_CI("one draw: nothing to merge");
    expectMergedAsSeparate(scene, 200, 150, [](const Drawn&, const Drawn&, const char*) {});
}

INSTANTIATE_TEST_SUITE_P(Scenes, MergedDrawsOfEveryScene,
                         ::testing::Values("lab08", "multilight", "materials", "interpolation", "lights256",
                                           "textured", "hard/lab08_offset_1e5", "hard/near_1e_4_far_1e6",
                                           "hard/shininess", "hard/subpixel_triangles"),
                         test::ParamName{});

} // namespace
