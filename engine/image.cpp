#include "image.h"
#include "error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

namespace pl {
namespace {

std::string temporaryPath(const std::string& path) {
    return path + ".partial";
}

void commit(const std::string& tmp, const std::string& path) {
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(path + ": cannot be written");
    }
}

double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

} // namespace

uint8_t quantize(float linear, bool srgb) {
    double c = std::isfinite(linear) ? std::clamp(double(linear), 0.0, 1.0) : 0.0;
    if (srgb) c = srgbEncode(c);
    return uint8_t(std::lround(c * 255.0));
}

void writePng(const std::string& path, const Image& image, bool srgb) {
    std::vector<uint8_t> rgba(size_t(image.width) * image.height * 4);
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i) {
        for (int k = 0; k < 3; ++k)
            rgba[i * 4 + size_t(k)] = quantize(image.rgb[i * 3 + size_t(k)], srgb);
        rgba[i * 4 + 3] = 255;
    }
    std::string tmp = temporaryPath(path);
    if (!stbi_write_png(tmp.c_str(), int(image.width), int(image.height), 4, rgba.data(),
                        int(image.width) * 4)) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw Error(path + ": cannot be written");
    }
    commit(tmp, path);
}

void writePfm(const std::string& path, const Image& image) {
    std::string tmp = temporaryPath(path);
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) throw Error(path + ": cannot be written");
        out << "PF\n" << image.width << " " << image.height << "\n-1.0\n";
        // PFM stores the bottom row first; a negative scale means little-endian floats.
        for (uint32_t row = image.height; row-- > 0;)
            out.write(reinterpret_cast<const char*>(image.at(0, row)), std::streamsize(image.width) * 3 * 4);
        if (!out) {
            out.close();
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw Error(path + ": cannot be written");
        }
    }
    commit(tmp, path);
}

bool isPfm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[2] = {};
    in.read(magic, 2);
    return in && magic[0] == 'P' && (magic[1] == 'F' || magic[1] == 'f');
}

Image readImage(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot be opened");
    if (isPfm(path)) {
        std::string magic;
        uint32_t w = 0, h = 0;
        double scale = 0;
        in >> magic >> w >> h >> scale;
        in.get();
        if (!in || w == 0 || h == 0 || w > 65536 || h > 65536) throw Error(path + ": malformed PFM header");
        if (scale >= 0) throw Error(path + ": big-endian PFM is not supported");
        int channels = magic == "PF" ? 3 : 1;
        std::vector<float> data(size_t(w) * h * size_t(channels));
        in.read(reinterpret_cast<char*>(data.data()), std::streamsize(data.size() * 4));
        if (!in) throw Error(path + ": PFM data is truncated");
        Image img(w, h);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                for (int k = 0; k < 3; ++k)
                    img.at(x, h - 1 - y)[k] =
                        data[(size_t(y) * w + x) * size_t(channels) + size_t(channels == 3 ? k : 0)];
        return img;
    }
    int w = 0, h = 0, n = 0;
    unsigned char* pixels = stbi_load(path.c_str(), &w, &h, &n, 3);
    if (!pixels) throw Error(path + ": not a PNG or PFM image (" + stbi_failure_reason() + ")");
    Image img{uint32_t(w), uint32_t(h)};
    for (size_t i = 0; i < img.rgb.size(); ++i)
        img.rgb[i] = float(pixels[i] / 255.0);
    stbi_image_free(pixels);
    return img;
}

DiffStats diffImages(const Image& a, const Image& b, double limit, const std::vector<uint8_t>* mask) {
    DiffStats s;
    double sumAbs = 0, sumSq = 0;
    size_t pixels = size_t(a.width) * a.height;
    for (size_t i = 0; i < pixels; ++i) {
        if (mask && !(*mask)[i]) continue;
        ++s.compared;
        double worst = 0;
        for (int k = 0; k < 3; ++k) {
            double d = std::abs(double(a.rgb[i * 3 + size_t(k)]) - double(b.rgb[i * 3 + size_t(k)]));
            if (!std::isfinite(d)) d = std::numeric_limits<double>::infinity();
            worst = std::max(worst, d);
            sumAbs += d;
            sumSq += d * d;
        }
        s.maxAbs = std::max(s.maxAbs, worst);
        if (worst > limit) ++s.over;
        if (worst > 1.0 / 255.0) s.shareOver255 += 1;
    }
    if (s.compared) {
        s.meanAbs = sumAbs / double(3 * s.compared);
        s.shareOver255 /= double(s.compared);
        double mse = sumSq / double(3 * s.compared);
        s.psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
    }
    return s;
}

} // namespace pl
