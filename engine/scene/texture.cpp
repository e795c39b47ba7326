#include "scene/texture.h"
#include "core/huge_pages.h"

#include <algorithm>
#include <cmath>

namespace pl {
namespace {

double srgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double linearToSrgb(double c) {
    return c <= 0.0031308 ? c * 12.92 : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

} // namespace

uint8_t srgbByteByFormula(double linear) {
    return uint8_t(std::lround(std::clamp(linearToSrgb(linear), 0.0, 1.0) * 255.0));
}

namespace {

// Mip levels by table (docs/scenes.md, "Textures"): the 256 sRGB bytes decoded once, exactly as
// srgbToLinear(b / 255.0), and the way back by thresholds: kBackToByte[b] is the smallest double that
// lround(clamp(linearToSrgb(x)) * 255) takes to b + 1, found by bisection on that very expression, so the
// byte of x is the count of thresholds at or below it: the formula's byte wherever the formula does not
// decrease (tests/test_image.cpp checks the means of a ramp's levels and of every pair of bytes).
struct SrgbTables {
    double toLinear[256];
    double unit[256]; // b / 255.0, for data channels
    double backToByte[255];
    SrgbTables() {
        for (int b = 0; b < 256; ++b) {
            toLinear[b] = srgbToLinear(b / 255.0);
            unit[b] = b / 255.0;
        }
        for (int b = 0; b < 255; ++b) {
            double lo = 0.0, hi = 1.0; // byteOf(lo) <= b < byteOf(hi)
            while (true) {
                const double mid = lo + (hi - lo) / 2;
                if (mid == lo || mid == hi) break;
                (srgbByteByFormula(mid) > b ? hi : lo) = mid;
            }
            backToByte[b] = hi;
        }
        for (size_t i = 0; i <= kBuckets; ++i)
            startByte[i] =
                uint8_t(std::upper_bound(backToByte, backToByte + 255, double(i) / kBuckets) - backToByte);
    }
    // The byte at the start of each of kBuckets equal steps of [0, 1]: where the thresholds' count is found.
    static constexpr size_t kBuckets = 4096;
    uint8_t startByte[kBuckets + 1];
};

const SrgbTables& srgbTables() {
    static const SrgbTables tables;
    return tables;
}

uint8_t srgbByte(double linear) {
    const SrgbTables& tables = srgbTables();
    if (!(linear > 0.0)) return 0;
    if (linear >= 1.0) return 255;
    // x * 4096 is exact, so the bucket starts at or below x; a bucket spans at most two thresholds.
    unsigned b = tables.startByte[size_t(linear * SrgbTables::kBuckets)];
    while (b < 255 && linear >= tables.backToByte[b])
        ++b;
    return uint8_t(b);
}

// A texel index, an integer held in a double, wrapped into [0, size) by the sampler's mode before any cast:
// the loaders keep coordinates within kMaxTexCoord, but no double here can overflow an integer (fmod is
// exact).
int wrapIndex(double i, int size, Wrap mode) {
    if (!std::isfinite(i)) return 0;
    switch (mode) {
    case Wrap::ClampToEdge:
        return int(std::clamp(i, 0.0, double(size - 1)));
    case Wrap::MirroredRepeat: {
        const double period = 2.0 * size;
        double m = std::fmod(i, period);
        if (m < 0) m += period;
        return int(m < size ? m : period - 1 - m);
    }
    default: {
        double m = std::fmod(i, double(size));
        if (m < 0) m += size;
        return int(m);
    }
    }
}

glm::dvec4 texel(const Rgba8Image& level, bool srgb, double x, double y, const Sampler& s) {
    int xi = wrapIndex(x, int(level.width), s.wrapS), yi = wrapIndex(y, int(level.height), s.wrapT);
    const uint8_t* p = &level.rgba[(size_t(yi) * level.width + size_t(xi)) * 4];
    glm::dvec4 c(p[0] / 255.0, p[1] / 255.0, p[2] / 255.0, p[3] / 255.0);
    if (srgb)
        for (int k = 0; k < 3; ++k)
            c[k] = srgbToLinear(c[k]);
    return c;
}

glm::dvec4 sampleLevel(const SceneTexture& t, size_t levelIndex, glm::dvec2 uv, bool linear) {
    const Rgba8Image& level = t.image->level(levelIndex);
    const bool srgb = t.image->srgb;
    double u = uv.x * level.width, v = uv.y * level.height;
    if (!linear) return texel(level, srgb, std::floor(u), std::floor(v), t.sampler);
    u -= 0.5;
    v -= 0.5;
    double i0 = std::floor(u), j0 = std::floor(v), a = u - i0, b = v - j0;
    auto at = [&](double i, double j) { return texel(level, srgb, i, j, t.sampler); };
    return (1 - a) * (1 - b) * at(i0, j0) + a * (1 - b) * at(i0 + 1, j0) + (1 - a) * b * at(i0, j0 + 1) +
           a * b * at(i0 + 1, j0 + 1);
}

} // namespace

Sampler samplerFromGltf(int magFilter, int minFilter, int wrapS, int wrapT) {
    Sampler s;
    s.magLinear = magFilter != 9728;
    switch (minFilter) {
    case 9728: // NEAREST
    case 9729: // LINEAR
        s.minLinear = minFilter == 9729;
        s.mipmaps = false;
        break;
    case 9984: // NEAREST_MIPMAP_NEAREST
    case 9985: // LINEAR_MIPMAP_NEAREST
    case 9986: // NEAREST_MIPMAP_LINEAR
    case 9987: // LINEAR_MIPMAP_LINEAR
        s.minLinear = minFilter == 9985 || minFilter == 9987;
        s.mipLinear = minFilter == 9986 || minFilter == 9987;
        break;
    default:
        break;
    }
    auto wrap = [](int w) {
        return w == 33071 ? Wrap::ClampToEdge : w == 33648 ? Wrap::MirroredRepeat : Wrap::Repeat;
    };
    s.wrapS = wrap(wrapS);
    s.wrapT = wrap(wrapT);
    return s;
}

Sampler withFiltering(Sampler s, Filtering f) {
    s.magLinear = s.minLinear = f != Filtering::Nearest;
    s.mipmaps = s.mipLinear = f == Filtering::Trilinear || f == Filtering::Anisotropic;
    s.anisotropy = f == Filtering::Anisotropic ? 16.0f : 1.0f;
    return s;
}

namespace {

// lround(x) for 0 <= x < 2^52, without the library call: x less its whole part is exact there.
uint8_t roundHalfAway(double x) {
    const long long whole = static_cast<long long>(x);
    return uint8_t(whole + (x - double(whole) >= 0.5));
}

// A data channel's level byte: lround(255 m), m the mean of the four bytes' b / 255.0 summed in the chain's
// order (docs/scenes.md, "Textures"). m is within 1e-15 of s / 1020 (s the bytes' sum), so 255 m is within
// 1e-12 of s / 4: unless s / 4 ends in exactly .5, the nearest whole number is (s + 2) / 4 whatever the
// rounding. At .5 the rounding decides, and the double mean is taken as always.
uint8_t dataMean(const double* unit, uint8_t a, uint8_t b, uint8_t c, uint8_t d) {
    const unsigned sum = unsigned(a) + b + c + d;
    if ((sum & 3) != 2) return uint8_t((sum + 2) >> 2);
    const double mean = (unit[a] + unit[b] + unit[c] + unit[d]) / 4;
    return roundHalfAway(std::clamp(mean, 0.0, 1.0) * 255.0);
}

} // namespace

// One level from the one above it: each texel the mean of the 2x2 (or fewer, at an odd edge) below it, in
// linear light where the texture is sRGB; rows [y0, y1) of it. Summed in the order (0,0), (1,0), (0,1),
// (1,1), as the reference's levels always were.
void downsampleRows(const Rgba8Image& up, Rgba8Image& down, bool srgb, uint32_t y0, uint32_t y1) {
    const SrgbTables& tables = srgbTables();
    const size_t rowBytes = size_t(up.width) * 4;
    const size_t colorChannels = srgb ? 3 : 0; // the channels averaged in linear light
    for (uint32_t y = y0; y < y1; ++y) {
        const uint8_t* row0 = &up.rgba[size_t(2 * y) * rowBytes];
        const uint8_t* row1 = &up.rgba[size_t(std::min(2 * y + 1, up.height - 1)) * rowBytes];
        uint8_t* out = &down.rgba[size_t(y) * down.width * 4];
        for (uint32_t x = 0; x < down.width; ++x, out += 4) {
            const size_t x0 = size_t(2 * x) * 4, x1 = size_t(std::min(2 * x + 1, up.width - 1)) * 4;
            size_t k = 0;
            for (; k < colorChannels; ++k) {
                const double* linear = tables.toLinear;
                out[k] = srgbByte((linear[row0[x0 + k]] + linear[row0[x1 + k]] + linear[row1[x0 + k]] +
                                   linear[row1[x1 + k]]) /
                                  4);
            }
            for (; k < 4; ++k)
                out[k] = dataMean(tables.unit, row0[x0 + k], row0[x1 + k], row1[x0 + k], row1[x1 + k]);
        }
    }
}

TextureLevels buildMipChain(std::shared_ptr<const Rgba8Image> base, bool srgb, const std::string& name) {
    TextureLevels t;
    t.srgb = srgb;
    t.name = name;
    t.base = std::move(base);
    while (t.level(t.count() - 1).width > 1 || t.level(t.count() - 1).height > 1) {
        const Rgba8Image& up = t.level(t.count() - 1);
        Rgba8Image down;
        down.width = std::max(1u, up.width / 2);
        down.height = std::max(1u, up.height / 2);
        resizeOnHugePages(down.rgba, size_t(down.width) * down.height * 4);
        downsampleRows(up, down, srgb, 0, down.height);
        t.mips.push_back(std::move(down));
    }
    return t;
}

glm::dvec4 sampleTexture(const SceneTexture& t, glm::dvec2 uv, double lod) {
    if (!(lod > 0.0) || !t.sampler.mipmaps || t.image->count() == 1) {
        bool linear = lod > 0.0 ? t.sampler.minLinear : t.sampler.magLinear;
        return sampleLevel(t, 0, uv, linear);
    }
    const double top = double(t.image->count() - 1);
    const double d = std::min(lod, top);
    if (!t.sampler.mipLinear) {
        size_t level = size_t(std::max(0.0, std::ceil(d + 0.5) - 1.0)); // Vulkan's nearest level
        return sampleLevel(t, std::min(level, t.image->count() - 1), uv, t.sampler.minLinear);
    }
    size_t lo = size_t(std::floor(d)), hi = std::min(lo + 1, t.image->count() - 1);
    double f = d - std::floor(d);
    return (1 - f) * sampleLevel(t, lo, uv, t.sampler.minLinear) +
           f * sampleLevel(t, hi, uv, t.sampler.minLinear);
}

} // namespace pl
