#include "core/error.h"
#include "helpers.h"
#include "core/image.h"
#include "scene/derived_textures.h"
#include "scene/texture.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <cstring>
#include <memory>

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
    // Where the rounding turns: the floats around each midpoint (k + 1/2) / 255 go to the step round() gives
    // their product with 255, which is exact in a double.
    for (int k = 0; k < 255; ++k) {
        float c = float((k + 0.5) / 255.0);
        for (int i = 0; i < 3; ++i)
            c = std::nextafter(c, 0.0f);
        for (int i = 0; i < 7; ++i, c = std::nextafter(c, 1.0f))
            ASSERT_EQ(quantize(c, false), std::lround(double(c) * 255.0)) << "step " << k << ", " << c;
    }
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

// The mip chain's way back from linear light to sRGB bytes is a table of thresholds: it must give the
// formula's byte for every mean a level holds: every level of a ramp image, and the mean of every pair of
// bytes (a 2x1 image's level 1), each summed in the chain's own order.
TEST(Texture, MipChainsSrgbTableIsTheFormula) {
    auto linear = [](int b) {
        const double c = b / 255.0;
        return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    };
    Rgba8Image ramp;
    ramp.width = 256;
    ramp.height = 256;
    ramp.rgba.resize(256 * 256 * 4);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x)
            for (int k = 0; k < 4; ++k)
                ramp.rgba[(size_t(y) * 256 + size_t(x)) * 4 + size_t(k)] =
                    uint8_t((x * 7 + y * 13 + k * 5) % 256);
    TextureLevels chain = buildMipChain(std::make_shared<const Rgba8Image>(ramp), true, "ramp");
    ASSERT_EQ(chain.count(), 9u);
    for (size_t l = 1; l < chain.count(); ++l) {
        const Rgba8Image& up = chain.level(l - 1);
        const Rgba8Image& down = chain.level(l);
        for (uint32_t y = 0; y < down.height; ++y)
            for (uint32_t x = 0; x < down.width; ++x) {
                double sum = 0;
                for (uint32_t dy = 0; dy < 2; ++dy)
                    for (uint32_t dx = 0; dx < 2; ++dx)
                        sum += linear(up.rgba[(size_t(2 * y + dy) * up.width + 2 * x + dx) * 4]);
                ASSERT_EQ(down.rgba[(size_t(y) * down.width + x) * 4], srgbByteByFormula(sum / 4))
                    << "level " << l << " texel " << x << "," << y;
            }
    }
    for (int a = 0; a < 256; ++a) {
        // A chain of a 2x1 image holds the mean of a pair; of a 1x1, the texel itself.
        for (int b = 0; b < 256; ++b) {
            Rgba8Image pair{2, 1, {uint8_t(a), 0, 0, 255, uint8_t(b), 0, 0, 255}};
            TextureLevels c = buildMipChain(std::make_shared<const Rgba8Image>(pair), true, "pair");
            ASSERT_EQ(c.level(1).rgba[0],
                      srgbByteByFormula((linear(a) + linear(b) + linear(a) + linear(b)) / 4))
                << a << "," << b;
        }
    }
}

// A data channel's level byte is the formula's, lround(255 * mean of b / 255.0), for every sum of four bytes
// and every way to make the sums that end in .5 (the only ones the double rounding decides): 2x2 blocks of
// every pair (a, b) over two rows of other bytes, and as many blocks of random bytes.
TEST(Texture, MipChainsDataChannelsAreTheFormula) {
    constexpr uint32_t kSize = 1024;
    Rgba8Image image{kSize, kSize, std::vector<uint8_t>(size_t(kSize) * kSize * 4)};
    uint32_t random = 12345;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x)
            for (uint32_t k = 0; k < 4; ++k) {
                random = random * 1664525u + 1013904223u;
                const uint32_t block = (y / 2) * (kSize / 2) + x / 2; // 2x2 blocks, row by row
                uint8_t byte = uint8_t(random >> 24);
                if (block < 65536 && k < 2) // the first 65,536 blocks: every pair (a, b) in the top row
                    byte = y % 2 == 0 ? uint8_t(x % 2 == 0 ? block >> 8 : block & 255) : uint8_t(byte | k);
                image.rgba[(size_t(y) * kSize + x) * 4 + k] = byte;
            }
    TextureLevels chain = buildMipChain(std::make_shared<const Rgba8Image>(image), false, "data");
    const Rgba8Image& down = chain.level(1);
    size_t halves = 0;
    for (uint32_t y = 0; y < down.height; ++y)
        for (uint32_t x = 0; x < down.width; ++x)
            for (uint32_t k = 0; k < 4; ++k) {
                auto byteAt = [&](uint32_t dx, uint32_t dy) {
                    return image.rgba[(size_t(2 * y + dy) * kSize + 2 * x + dx) * 4 + k];
                };
                const uint8_t a = byteAt(0, 0), b = byteAt(1, 0), c = byteAt(0, 1), d = byteAt(1, 1);
                const double mean = (a / 255.0 + b / 255.0 + c / 255.0 + d / 255.0) / 4;
                halves += (unsigned(a) + b + c + d) % 4 == 2;
                ASSERT_EQ(down.rgba[(size_t(y) * down.width + x) * 4 + k],
                          uint8_t(std::lround(std::clamp(mean, 0.0, 1.0) * 255.0)))
                    << "bytes " << int(a) << " " << int(b) << " " << int(c) << " " << int(d);
            }
    EXPECT_GT(halves, size_t(200000)) << "sums ending in .5, where the double decides";
}

namespace {

pl::Rgba8Image imageOf(uint32_t w, uint32_t h,
                       const std::function<std::array<uint8_t, 4>(uint32_t, uint32_t)>& f) {
    pl::Rgba8Image image{w, h, std::vector<uint8_t>(size_t(w) * h * 4)};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const auto t = f(x, y);
            std::memcpy(&image.rgba[(size_t(y) * w + x) * 4], t.data(), 4);
        }
    return image;
}

const uint8_t* texel(const pl::Rgba8Image& image, uint32_t x, uint32_t y) {
    return &image.rgba[(size_t(y) * image.width + x) * 4];
}

} // namespace

TEST(DerivedTexture, LevelHeightsAreTheUnperturbedNormal) {
    const pl::Rgba8Image flat =
        pl::normalsFromHeights(imageOf(5, 3,
                                       [](uint32_t, uint32_t) {
                                           return std::array<uint8_t, 4>{90, 90, 90, 255};
                                       }),
                               pl::Channel::Luminance, 1.0, false);
    for (size_t i = 0; i < flat.rgba.size(); i += 4)
        ASSERT_TRUE(flat.rgba[i] == 128 && flat.rgba[i + 1] == 128 && flat.rgba[i + 2] == 255) << i;
}

TEST(DerivedTexture, HeightsRisingRightTiltTheNormalLeftByTheirSlope) {
    // 8 texels, each 32/255 above the last, over one unit of u: dH/du = 8 * 32/255; clamped, so no wrap at
    // the edges.
    const pl::Rgba8Image ramp = imageOf(8, 4, [](uint32_t x, uint32_t) {
        return std::array<uint8_t, 4>{uint8_t(32 * x), uint8_t(32 * x), uint8_t(32 * x), 255};
    });
    const double strength = 3.0, slope = strength * pl::kBumpHeightPerUnit * 8 * 32 / 255.0;
    const pl::Rgba8Image n = pl::normalsFromHeights(ramp, pl::Channel::Red, strength, true);
    const uint8_t* t = texel(n, 4, 2);
    const double nx = t[0] / 127.5 - 1, nz = t[2] / 127.5 - 1;
    EXPECT_NEAR(nx / nz, -slope, 2.0 / 255) << int(t[0]) << " " << int(t[2]);
    EXPECT_EQ(t[1], 128);
    // Wrapping, the left edge sees the right edge's height beside it: a cliff the other way.
    const pl::Rgba8Image wrapped = pl::normalsFromHeights(ramp, pl::Channel::Red, strength, false);
    EXPECT_GT(texel(wrapped, 0, 0)[0], 128);
    EXPECT_EQ(texel(wrapped, 4, 2)[0], t[0]);
}

TEST(DerivedTexture, NormalMapsAreToldFromHeightMaps) {
    EXPECT_TRUE(pl::looksLikeNormalMap(imageOf(4, 4, [](uint32_t x, uint32_t) {
        return std::array<uint8_t, 4>{uint8_t(110 + 8 * x), 128, 250, 255};
    })));
    EXPECT_FALSE(pl::looksLikeNormalMap(imageOf(4, 4, [](uint32_t x, uint32_t) {
        return std::array<uint8_t, 4>{uint8_t(60 * x), uint8_t(60 * x), uint8_t(60 * x), 255};
    })));
    EXPECT_FALSE(pl::looksLikeNormalMap( // a blue picture is not a normal map unless its blue dominates
        imageOf(4, 4, [](uint32_t, uint32_t) {
            return std::array<uint8_t, 4>{120, 140, 170, 255};
        })));
}

TEST(DerivedTexture, AlphaComesFromTheMapsChannelResampledOntoTheColor) {
    const pl::Rgba8Image color = imageOf(4, 2, [](uint32_t x, uint32_t) {
        return std::array<uint8_t, 4>{uint8_t(x), 7, 9, 255};
    });
    // Opaque grey: the grey is the alpha (Matte, map_d's default); the left texel 0, the right 255.
    const pl::Rgba8Image grey = imageOf(2, 1, [](uint32_t x, uint32_t) {
        return x ? std::array<uint8_t, 4>{255, 255, 255, 255} : std::array<uint8_t, 4>{0, 0, 0, 255};
    });
    const pl::Rgba8Image out = pl::withAlphaFrom(&color, grey, pl::Channel::Matte);
    ASSERT_EQ(out.width, 4u);
    ASSERT_EQ(out.height, 2u);
    // Output texel centers 0.5, 1.5, 2.5, 3.5 of 4 fall at -0.25, 0.25, 0.75, 1.25 of the map's 2 texels.
    const uint8_t expected[4] = {0, 64, 191, 255};
    for (uint32_t x = 0; x < 4; ++x) {
        EXPECT_EQ(texel(out, x, 1)[3], expected[x]) << x;
        EXPECT_EQ(texel(out, x, 1)[0], x); // the color's own texels stay
    }
    // A map with an alpha channel of its own gives that alpha; without a color the base is white.
    const pl::Rgba8Image holes = imageOf(2, 2, [](uint32_t x, uint32_t) {
        return std::array<uint8_t, 4>{0, 0, 0, uint8_t(x ? 200 : 0)};
    });
    const pl::Rgba8Image white = pl::withAlphaFrom(nullptr, holes, pl::Channel::Matte);
    EXPECT_EQ(texel(white, 1, 0)[3], 200);
    EXPECT_EQ(texel(white, 0, 0)[3], 0);
    EXPECT_EQ(texel(white, 0, 0)[0], 255);
    EXPECT_EQ(pl::withAlphaFrom(nullptr, holes, pl::Channel::Red).rgba[3], 0);
}
