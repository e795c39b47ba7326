#include "error.h"
#include "helpers.h"
#include "image.h"

#include <gtest/gtest.h>

#include <cstring>

namespace {

using namespace pl;

TEST(Image, QuantizeIsRoundClampTimes255) {
    EXPECT_EQ(quantize(0.0f, false), 0);
    EXPECT_EQ(quantize(1.0f, false), 255);
    EXPECT_EQ(quantize(2.0f, false), 255);
    EXPECT_EQ(quantize(-1.0f, false), 0);
    EXPECT_EQ(quantize(0.5f, false), 128); // round(127.5)
    EXPECT_EQ(quantize(0.25f, false), 64); // round(63.75)
    EXPECT_EQ(quantize(0.5f, true), 188);  // sRGB(0.5) = 0.7354
}

TEST(Image, PfmRoundTripKeepsUnclampedValuesAndRowOrder) {
    auto dir = test::tempDir("pfm");
    Image img(3, 2);
    for (size_t i = 0; i < img.rgb.size(); ++i)
        img.rgb[i] = float(i) * 0.75f - 1.0f;
    writePfm((dir / "a.pfm").string(), img);
    std::string bytes = test::readFile(dir / "a.pfm");
    EXPECT_EQ(bytes.substr(0, 12), "PF\n3 2\n-1.0\n");
    // The first stored row is the bottom row (row 1).
    float first;
    std::memcpy(&first, bytes.data() + 12, 4);
    EXPECT_EQ(first, img.at(0, 1)[0]);
    Image back = readImage((dir / "a.pfm").string());
    EXPECT_EQ(back.rgb, img.rgb);
    EXPECT_FALSE(std::filesystem::exists(dir / "a.pfm.partial"));
}

TEST(Image, PngRoundTrip) {
    auto dir = test::tempDir("png");
    Image img(2, 2);
    img.at(1, 0)[0] = 1.0f;
    img.at(0, 1)[2] = 0.5f;
    writePng((dir / "a.png").string(), img);
    Image back = readImage((dir / "a.png").string());
    EXPECT_EQ(back.at(1, 0)[0], 1.0f);
    EXPECT_NEAR(back.at(0, 1)[2], 128 / 255.0, 1e-7);
}

TEST(Image, DiffCountsPixelsOverTheLimit) {
    Image a(4, 1), b(4, 1);
    b.at(1, 0)[1] = 0.1f;
    b.at(2, 0)[2] = 0.001f;
    DiffStats s = diffImages(a, b, 0.01);
    EXPECT_EQ(s.compared, 4u);
    EXPECT_EQ(s.over, 1u);
    EXPECT_NEAR(s.maxAbs, 0.1, 1e-7);
    std::vector<uint8_t> mask = {1, 0, 1, 1};
    EXPECT_EQ(diffImages(a, b, 0.01, &mask).over, 0u);
}

TEST(Image, UnwritablePathLeavesNothing) {
    Image img(1, 1);
    EXPECT_THROW(writePng("/nonexistent-dir/x.png", img), Error);
    EXPECT_FALSE(std::filesystem::exists("/nonexistent-dir/x.png.partial"));
}

} // namespace
