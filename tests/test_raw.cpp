// phonglab-raw, the minimal program the bench compares frame times with, must draw what phonglab draws: the
// same sphere and floor, under the same light, to the same pixels. Otherwise its time is no floor for ours.
#include "gpu_fixture.h"
#include "helpers.h"
#include "core/image.h"
#include "scene/load_scene.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace {

using namespace pl;
class RawProgram : public test::Gpu {};

TEST_F(RawProgram, DrawsWhatPhonglabDraws) {
    const uint32_t W = 320, H = 180;
    auto dir = test::tempDir("raw-same-draw");
    auto ppm = dir / "raw.ppm";
    std::string cmd = std::string("'") + test::kPhonglabRawExe + "' " + std::to_string(W) + " " +
                      std::to_string(H) + " 1 '" + ppm.string() + "' >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::string data = test::readFile(ppm);
    unsigned w = 0, h = 0;
    int header = 0;
    ASSERT_EQ(std::sscanf(data.c_str(), "P6 %u %u 255%n", &w, &h, &header), 2);
    ASSERT_EQ(w, W);
    ASSERT_EQ(h, H);
    const auto* raw = reinterpret_cast<const unsigned char*>(data.data()) + header + 1;
    ASSERT_EQ(data.size(), size_t(header) + 1 + size_t(W) * H * 3);

    Scene lab = loadScene(test::sourcePath("scenes/lab08.gltf"));
    Scene plain = lab; // the bench's limit draw: the sphere (draw 0) and the floor (draw 3)
    plain.draws = {lab.draws[0], lab.draws[3]};
    toggleSpot(plain.lights[0]); // the lab's spot, as F makes it
    FrameSettings settings;
    settings.width = W;
    settings.height = H;
    // Pixels where phonglab's frame and the raw program's differ by more than 2/255 in some channel.
    size_t brightest = 0;
    auto differing = [&](const GpuFrame& ours) {
        size_t off = 0;
        for (size_t i = 0; i < size_t(W) * H; ++i) {
            int worst = 0;
            for (int c = 0; c < 3; ++c) {
                int mine = pl::quantize(ours.color.rgb[3 * i + c], false), theirs = raw[3 * i + c];
                worst = std::max(worst, std::abs(mine - theirs));
                brightest = std::max<size_t>(brightest, theirs);
            }
            off += worst > 2;
        }
        return off;
    };
    size_t off = differing(render(plain, settings));
    // The floor's ambient alone is 0.125 (32); under the spot it reaches 0.375 (96).
    EXPECT_GT(brightest, 80u) << "the spot on the floor is missing";
    // At most a few silhouette pixels may differ: the two build their vertices with different float
    // roundings (on lavapipe none does).
    const size_t allowed = size_t(W) * H / 1000;
    EXPECT_LE(off, allowed) << off << " pixels differ by more than 2/255";
    // And the comparison sees a small change of the light: 10% more intensity.
    plain.lights[0].intensity *= 1.1;
    size_t changed = differing(render(plain, settings));
    EXPECT_GT(changed, 4 * allowed) << "a 10% change of the intensity moves only " << changed << " pixels";
}

} // namespace
