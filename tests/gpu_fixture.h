#pragma once
// GPU tests render on the Vulkan device with the Khronos validation layer on; any message it reports fails.
#include "reference/reference.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace test {

// The pipeline cache, and the specialized SPIR-V beside it, that the GPU tests share in the system temp dir
// rather than the user's: each specialized module is built once for the whole suite, not in every test
// process (files are written whole, so parallel tests are safe). tests/test_specialized_spirv.cpp tests the
// folder itself in folders of its own.
inline std::string sharedPipelineCache() {
    return (std::filesystem::temp_directory_path() / "phonglab-test-cache" / "pipelines.bin").string();
}

// One device for the whole process, made with the validation layer: ctest runs a scene's variants in one
// process (tests/ctest_groups.py), and starting lavapipe and the layer once instead of once a test took half
// the time of a small case. Each test still fails on a message the layer reports during it.
class Gpu : public ::testing::Test {
  public:
    static pl::Context*& sharedSlot() {
        static pl::Context* c = nullptr;
        return c;
    }
    static pl::Context& shared() {
        pl::Context*& c = sharedSlot();
        if (!c) {
            c = new pl::Context;
            pl::ContextOptions o;
            o.validation = true;
            pl::createContext(*c, o);
        }
        return *c;
    }
    void SetUp() override { messagesBefore = ctx.validationMessages.load(); }
    void TearDown() override {
        EXPECT_EQ(ctx.validationMessages.load(), messagesBefore)
            << "the validation layer reported messages (see stderr)";
    }
    uint32_t messagesBefore = 0;

    pl::GpuFrame render(const pl::Scene& scene, const pl::FrameSettings& settings, bool lightLists = true,
                        bool everyEffect = false) {
        pl::RendererOptions ro;
        ro.lightLists = lightLists;
        ro.everyEffect = everyEffect;
        pl::GpuFrame f = renderWith(scene, settings, ro);
        EXPECT_EQ(pl::countNonFinite(f.color), 0u)
            << "NaN or infinity in the frame"; // an error in every test
        return f;
    }
    // The same with any renderer options, and no check of the values.
    pl::GpuFrame renderWith(const pl::Scene& scene, const pl::FrameSettings& settings,
                            pl::RendererOptions ro) {
        pl::Renderer r;
        ro.pipelineCachePath = sharedPipelineCache();
        pl::createRenderer(r, ctx, scene, ro);
        pl::GpuFrame f = pl::renderFrame(r, scene, settings);
        pl::destroyRenderer(r);
        return f;
    }

    pl::Context& ctx = shared();
};

// The shared device is destroyed after the last test, under the validation layer, which then reports any
// object a test left behind (a leaked pipeline, buffer or pool): a message counted after the last test fails
// the run.
class SharedContextEnvironment : public ::testing::Environment {
  public:
    void TearDown() override {
        pl::Context*& c = Gpu::sharedSlot();
        if (!c) return;
        const uint32_t before = c->validationMessages.load();
        pl::destroyContext(*c);
        EXPECT_EQ(c->validationMessages.load(), before) << "the validation layer reported messages when the "
                                                           "device was destroyed: an object was left behind";
        delete c;
        c = nullptr;
    }
};
inline ::testing::Environment* const kSharedContextEnvironment =
    ::testing::AddGlobalTestEnvironment(new SharedContextEnvironment);

// Pixels where both renderers saw the same triangle: the only ones where a comparison of shading is fair.
// Silhouettes and triangle edges drop out here, by coverage, never by a looser tolerance.
struct Agreement {
    std::vector<uint8_t> mask;
    size_t sameCoverage = 0, covered = 0, total = 0;
};

// Pixels a frame covers (any triangle), and how many.
inline std::vector<uint8_t> coveredMask(const pl::GpuFrame& frame, size_t& count) {
    std::vector<uint8_t> mask(frame.ids.size());
    count = 0;
    for (size_t i = 0; i < mask.size(); ++i)
        count += mask[i] = frame.ids[i] != pl::kBackgroundId;
    return mask;
}

// The GPU's color with each channel's difference from the reference reduced by the reference's allowance
// (ReferenceFrame::allowance: where a minified texture lets the level of detail move), so that the usual
// tolerance then applies to what is left.
inline pl::Image beyondAllowance(const pl::Image& gpu, const pl::ReferenceFrame& ref) {
    if (ref.allowance.empty()) return gpu;
    pl::Image out = gpu;
    for (size_t c = 0; c < out.rgb.size(); ++c) {
        double g = gpu.rgb[c], r = ref.color.rgb[c], d = g - r, room = ref.allowance[c];
        out.rgb[c] = float(std::abs(d) <= room ? r : r + (d > 0 ? d - room : d + room));
    }
    return out;
}

// Backward stability (docs/hard-cases.md): per channel, how much the exact image changes when every light
// moves by `spacing` along each axis, either way.
inline std::vector<double> lightMoveSpread(const pl::Scene& scene, const pl::FrameSettings& settings,
                                           const pl::ReferenceFrame& ref, double spacing) {
    std::vector<double> spread(ref.color.rgb.size(), 0.0);
    for (int axis = 0; axis < 3; ++axis)
        for (double sign : {-1.0, 1.0}) {
            pl::Scene moved = scene;
            for (pl::Light& l : moved.lights)
                l.position[axis] += sign * spacing;
            pl::ReferenceFrame r = pl::renderReference(moved, settings);
            for (size_t c = 0; c < spread.size(); ++c)
                spread[c] = std::max(spread[c], std::abs(double(r.color.rgb[c]) - ref.color.rgb[c]));
        }
    return spread;
}

// Not a black frame (docs/testing.md): the reference has light where both renderers cover, and the GPU's
// frame carries at least half of it there. Relative, so that it holds at any scale: a scene whose light is
// below the tolerance (scenes/hard/intensity_1e_8) would otherwise pass with a black frame.
inline void expectLit(const pl::GpuFrame& gpu, const pl::ReferenceFrame& ref,
                      const std::vector<uint8_t>& mask) {
    double g = 0, r = 0;
    for (size_t i = 0; i < mask.size(); ++i)
        if (mask[i])
            for (size_t k = 0; k < 3; ++k) {
                g += std::abs(double(gpu.color.rgb[i * 3 + k]));
                r += std::abs(double(ref.color.rgb[i * 3 + k]));
            }
    EXPECT_GT(r, 0.0) << "the reference is black where both renderers cover";
    EXPECT_GT(g, 0.5 * r) << "not lit: the frame carries " << g << " of the reference's " << r;
}

inline Agreement agreement(const pl::GpuFrame& gpu, const pl::ReferenceFrame& ref) {
    Agreement a;
    a.mask.assign(gpu.ids.size(), 0);
    for (size_t i = 0; i < gpu.ids.size(); ++i) {
        ++a.total;
        if (gpu.ids[i] == ref.ids[i]) ++a.sameCoverage;
        if (gpu.ids[i] == ref.ids[i] && gpu.ids[i] != pl::kBackgroundId) {
            a.mask[i] = 1;
            ++a.covered;
        }
    }
    return a;
}

} // namespace test
