#include "scene/derived_textures.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>

namespace pl {
namespace {

double luminance(const uint8_t* t) {
    return (0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]) / 255.0;
}

bool hasTranslucency(const Rgba8Image& image) {
    for (size_t i = 3; i < image.rgba.size(); i += 4)
        if (image.rgba[i] < 255) return true;
    return false;
}

// Each texel's value of a channel, 0..1, read from the bytes where it is needed (a copy in double would be
// twice the image).
struct ChannelReader {
    const Rgba8Image& image;
    Channel channel;
    ChannelReader(const Rgba8Image& i, Channel c)
        : image(i), channel(c == Channel::Matte && !hasTranslucency(i) ? Channel::Luminance : c) {}
    double operator()(size_t texel) const {
        const uint8_t* t = &image.rgba[4 * texel];
        switch (channel) {
        case Channel::Red:
            return t[0] / 255.0;
        case Channel::Green:
            return t[1] / 255.0;
        case Channel::Blue:
            return t[2] / 255.0;
        case Channel::Matte:
            return t[3] / 255.0;
        case Channel::Luminance:
            break;
        }
        return luminance(t);
    }
};

uint8_t unitByte(double v) {
    return uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

void putNormal(uint8_t* t, glm::dvec3 n) {
    n = glm::normalize(n);
    for (int k = 0; k < 3; ++k)
        t[k] = unitByte(n[k] * 0.5 + 0.5);
    t[3] = 255;
}

} // namespace

Channel channelFromImfchan(char imfchan) {
    switch (imfchan) {
    case 'r':
        return Channel::Red;
    case 'g':
        return Channel::Green;
    case 'b':
        return Channel::Blue;
    case 'l':
        return Channel::Luminance;
    default:
        return Channel::Matte;
    }
}

Rgba8Image normalsFromHeights(const Rgba8Image& heights, Channel channel, double strength, bool clamp) {
    const ChannelReader h(heights, channel);
    const int64_t w = heights.width, rows = heights.height;
    auto at = [&](int64_t x, int64_t y) {
        x = clamp ? std::clamp<int64_t>(x, 0, w - 1) : (x + w) % w;
        y = clamp ? std::clamp<int64_t>(y, 0, rows - 1) : (y + rows) % rows;
        return h(size_t(y * w + x));
    };
    // dH/du over two texels is (right - left) * w / 2; up the image is toward row 0.
    const double rise = strength * kBumpHeightPerUnit;
    Rgba8Image out{heights.width, heights.height, std::vector<uint8_t>(heights.rgba.size())};
    for (int64_t y = 0; y < rows; ++y)
        for (int64_t x = 0; x < w; ++x) {
            const double dHdu = (at(x + 1, y) - at(x - 1, y)) * double(w) / 2.0;
            const double dHdvUp = (at(x, y - 1) - at(x, y + 1)) * double(rows) / 2.0;
            putNormal(&out.rgba[size_t(4 * (y * w + x))], {-rise * dHdu, -rise * dHdvUp, 1.0});
        }
    return out;
}

bool looksLikeNormalMap(const Rgba8Image& image) {
    double mean[3] = {0, 0, 0};
    const size_t count = size_t(image.width) * image.height;
    for (size_t i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k)
            mean[k] += image.rgba[4 * i + k];
    for (double& m : mean)
        m /= 255.0 * double(count);
    return mean[2] > 0.6 && mean[2] > mean[0] + 0.15 && mean[2] > mean[1] + 0.15;
}

Rgba8Image scaledNormals(const Rgba8Image& normals, double scale) {
    Rgba8Image out = normals;
    for (size_t i = 0; i + 3 < out.rgba.size(); i += 4) {
        const uint8_t* t = &normals.rgba[i];
        putNormal(&out.rgba[i],
                  {scale * (t[0] / 127.5 - 1.0), scale * (t[1] / 127.5 - 1.0), t[2] / 127.5 - 1.0});
    }
    return out;
}

Rgba8Image withAlphaFrom(const Rgba8Image* color, const Rgba8Image& alpha, Channel channel) {
    const ChannelReader a(alpha, channel);
    Rgba8Image out = color ? *color
                           : Rgba8Image{alpha.width, alpha.height,
                                        std::vector<uint8_t>(size_t(alpha.width) * alpha.height * 4, 255)};
    const bool sameSize = out.width == alpha.width && out.height == alpha.height;
    auto alphaAt = [&](int64_t x, int64_t y) {
        x = std::clamp<int64_t>(x, 0, int64_t(alpha.width) - 1);
        y = std::clamp<int64_t>(y, 0, int64_t(alpha.height) - 1);
        return a(size_t(y) * alpha.width + size_t(x));
    };
    for (uint32_t y = 0; y < out.height; ++y)
        for (uint32_t x = 0; x < out.width; ++x) {
            double value = 0;
            if (sameSize) {
                value = a(size_t(y) * out.width + x);
            } else { // the output texel's center in the alpha map's texels, between its four nearest
                const double sx = (x + 0.5) * alpha.width / out.width - 0.5;
                const double sy = (y + 0.5) * alpha.height / out.height - 0.5;
                const double fx = std::floor(sx), fy = std::floor(sy), tx = sx - fx, ty = sy - fy;
                const int64_t ix = int64_t(fx), iy = int64_t(fy);
                value = (1 - ty) * ((1 - tx) * alphaAt(ix, iy) + tx * alphaAt(ix + 1, iy)) +
                        ty * ((1 - tx) * alphaAt(ix, iy + 1) + tx * alphaAt(ix + 1, iy + 1));
            }
            out.rgba[(size_t(y) * out.width + x) * 4 + 3] = unitByte(value);
        }
    return out;
}

} // namespace pl
