#include "image.h"
#include "error.h"
#include "output_files.h"
#include "untrusted_file.h"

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
#define STBI_ONLY_JPEG
#include <stb/stb_image.h>

namespace pl {

size_t countNonFinite(const Image& image) {
    size_t n = 0;
    for (float v : image.rgb)
        n += !std::isfinite(v);
    return n;
}

void requireFinite(const Image& image, const std::string& what) {
    if (size_t n = countNonFinite(image))
        throw Error(what + ": " + std::to_string(n) + " of " + std::to_string(image.rgb.size()) +
                    " channel values are not finite (NaN or infinity); nothing is written");
}

namespace {

double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(context);
    out->insert(out->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
}

// The largest image `diff` reads: 2^28 pixels (16384 x 16384), 3 GiB as floats.
constexpr uint64_t kMaxReadPixels = uint64_t(1) << 28;

Image readPfm(const std::string& path, const std::vector<unsigned char>& bytes) {
    // Header: "PF" or "Pf", width, height, scale, each followed by whitespace; then the rows.
    std::string header(reinterpret_cast<const char*>(bytes.data()), std::min<size_t>(bytes.size(), 128));
    char magic[3] = {};
    unsigned long w = 0, h = 0;
    double scale = 0;
    int used = 0;
    if (std::sscanf(header.c_str(), "%2s %lu %lu %lf%n", magic, &w, &h, &scale, &used) != 4 || used <= 0 ||
        size_t(used) >= header.size() || !std::isspace(static_cast<unsigned char>(header[size_t(used)])))
        throw Error(path + ": malformed PFM header");
    if (w == 0 || h == 0 || w > 65536 || h > 65536)
        throw Error(path + ": PFM size " + std::to_string(w) + "x" + std::to_string(h) +
                    " is not in 1..65536");
    if (uint64_t(w) * h > kMaxReadPixels)
        throw Error(path + ": PFM size " + std::to_string(w) + "x" + std::to_string(h) + " is over " +
                    std::to_string(kMaxReadPixels) + " pixels");
    if (!(scale < 0)) throw Error(path + ": big-endian PFM is not supported");
    const int channels = magic[1] == 'F' ? 3 : 1;
    const size_t dataStart = size_t(used) + 1;
    const uint64_t need = uint64_t(w) * h * uint64_t(channels) * 4;
    if (bytes.size() - dataStart < need)
        throw Error(path + ": PFM data is truncated (" + std::to_string(w) + "x" + std::to_string(h) +
                    " needs " + std::to_string(need) + " bytes, the file has " +
                    std::to_string(bytes.size() - dataStart) + ")");
    const unsigned char* data = bytes.data() + dataStart;
    Image img{uint32_t(w), uint32_t(h)};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            for (int k = 0; k < 3; ++k) {
                size_t i = (size_t(y) * w + x) * size_t(channels) + size_t(channels == 3 ? k : 0);
                std::memcpy(&img.at(x, uint32_t(h) - 1 - y)[k], data + i * 4, 4);
            }
    return img;
}

Image readPng(const std::string& path, const std::vector<unsigned char>& bytes) {
    // The size from the IHDR chunk that must come first, checked before stb_image allocates for it.
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 26 || std::memcmp(bytes.data(), signature, 8) != 0 ||
        std::memcmp(&bytes[12], "IHDR", 4) != 0)
        throw Error(path + ": not a PNG or PFM image");
    auto be32 = [&](size_t at) {
        return uint64_t(bytes[at]) << 24 | uint64_t(bytes[at + 1]) << 16 | uint64_t(bytes[at + 2]) << 8 |
               bytes[at + 3];
    };
    const uint64_t w = be32(16), h = be32(20);
    if (w == 0 || h == 0 || w * h > kMaxReadPixels)
        throw Error(path + ": PNG size " + std::to_string(w) + "x" + std::to_string(h) + " is not in 1.." +
                    std::to_string(kMaxReadPixels) + " pixels");
    // Deflate packs at most 1032 bytes into one, so the pixels a file can really hold are bounded by its
    // size; stb_image would otherwise allocate for the header's claim first (the image fuzzer's find).
    static const int channelsOf[7] = {1, 0, 3, 1, 2, 0, 4}; // by PNG color type
    const unsigned bitDepth = bytes[24], colorType = bytes[25];
    const uint64_t channels = colorType < 7 && channelsOf[colorType] ? uint64_t(channelsOf[colorType]) : 4;
    const uint64_t rawBytes = h * (1 + (w * channels * std::max(bitDepth, 1u) + 7) / 8);
    if (rawBytes > 1032 * uint64_t(bytes.size()) + 65536)
        throw Error(path + ": PNG size " + std::to_string(w) + "x" + std::to_string(h) + " needs " +
                    std::to_string(rawBytes) + " bytes of pixels, more than its " +
                    std::to_string(bytes.size()) + " bytes can hold compressed");
    if (bytes.size() > size_t(std::numeric_limits<int>::max()))
        throw Error(path + ": PNG file is over 2 GiB");
    int width = 0, height = 0, n = 0;
    unsigned char* pixels = stbi_load_from_memory(bytes.data(), int(bytes.size()), &width, &height, &n, 3);
    if (!pixels) {
        const char* reason = stbi_failure_reason();
        throw Error(path + ": not a readable PNG (" + (reason && *reason ? reason : "truncated or corrupt") +
                    ")");
    }
    Image img{uint32_t(width), uint32_t(height)};
    for (size_t i = 0; i < img.rgb.size(); ++i)
        img.rgb[i] = float(pixels[i] / 255.0);
    stbi_image_free(pixels);
    return img;
}

} // namespace

// stb_image 2.27 (Debian 12's) builds a JPEG Huffman table from up to 16 x 255 code counts into room for 256
// and reads as many symbol values after it, writing past both (the image fuzzer's find; stb 2.28 checks it).
// So every DHT segment is checked first, wherever it lies: before the first scan or between scans.
bool jpegHuffmanTablesFit(const std::vector<unsigned char>& b) {
    size_t i = 2; // after SOI
    bool entropy = false;
    while (i + 1 < b.size()) {
        if (b[i] != 0xFF) {
            ++i;
            continue;
        }
        const unsigned char m = b[i + 1];
        if (m == 0xFF) { // fill byte
            ++i;
            continue;
        }
        if (m == 0x00 || (m >= 0xD0 && m <= 0xD7) || m == 0x01) { // stuffed byte, restart, TEM: no length
            i += 2;
            continue;
        }
        if (m == 0xD9) return true; // EOI
        if (entropy && m != 0xC4 && m != 0xDA && m != 0xDD && m != 0xDB && (m < 0xE0 || m > 0xEF) &&
            m != 0xFE && m != 0xDC)
            return true;                    // a marker stb stops at
        if (i + 3 >= b.size()) return true; // truncated: stb says so
        const size_t length = size_t(b[i + 2]) << 8 | b[i + 3];
        if (length < 2 || i + 2 + length > b.size()) return true;
        if (m == 0xC4) {
            size_t at = i + 4, end = i + 2 + length;
            while (at + 17 <= end) {
                size_t n = 0;
                for (size_t k = 0; k < 16; ++k)
                    n += b[at + 1 + k];
                if (n > 256) return false;
                at += 17 + n;
            }
        }
        entropy = entropy || m == 0xDA;
        i += 2 + length;
    }
    return true;
}

Rgba8Image decodeTexture(const std::string& name, const std::vector<unsigned char>& bytes) {
    if (bytes.empty()) throw Error(name + ": the image is empty");
    if (bytes.size() > size_t(std::numeric_limits<int>::max()))
        throw Error(name + ": the image is over 2 GiB");
    if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8 && !jpegHuffmanTablesFit(bytes))
        throw Error(name + ": not a readable image (a JPEG Huffman table with more than 256 codes)");
    int w = 0, h = 0, n = 0;
    // A PNG's size is read from its IHDR first: stb_image refuses huge headers without saying why.
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() >= 24 && std::memcmp(bytes.data(), signature, 8) == 0 &&
        std::memcmp(&bytes[12], "IHDR", 4) == 0) {
        auto be32 = [&](size_t at) {
            return uint64_t(bytes[at]) << 24 | uint64_t(bytes[at + 1]) << 16 | uint64_t(bytes[at + 2]) << 8 |
                   bytes[at + 3];
        };
        const uint64_t pw = be32(16), ph = be32(20);
        if (pw == 0 || ph == 0 || pw * ph > kMaxTexturePixels)
            throw Error(name + ": image size " + std::to_string(pw) + "x" + std::to_string(ph) +
                        " is not in 1.." + std::to_string(kMaxTexturePixels) + " pixels");
    }
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n))
        throw Error(name + ": not a PNG or JPEG image phonglab can read");
    if (w <= 0 || h <= 0 || uint64_t(w) * uint64_t(h) > kMaxTexturePixels)
        throw Error(name + ": image size " + std::to_string(w) + "x" + std::to_string(h) + " is not in 1.." +
                    std::to_string(kMaxTexturePixels) + " pixels");
    // A PNG that claims more pixels than deflate can pack into its bytes is refused before decoding.
    if (bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' &&
        uint64_t(w) * uint64_t(h) > 1032 * uint64_t(bytes.size()) + 65536)
        throw Error(name + ": PNG size " + std::to_string(w) + "x" + std::to_string(h) +
                    " is more than its " + std::to_string(bytes.size()) + " bytes can hold compressed");
    unsigned char* pixels = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 4);
    if (!pixels) {
        const char* reason = stbi_failure_reason();
        throw Error(name + ": not a readable image (" +
                    (reason && *reason ? reason : "truncated or corrupt") + ")");
    }
    Rgba8Image img;
    img.width = uint32_t(w);
    img.height = uint32_t(h);
    img.rgba.assign(pixels, pixels + size_t(w) * size_t(h) * 4);
    stbi_image_free(pixels);
    return img;
}

uint8_t quantize(float linear, bool srgb) {
    double c = std::isfinite(linear) ? std::clamp(double(linear), 0.0, 1.0) : 0.0;
    if (srgb) c = srgbEncode(c);
    return uint8_t(std::lround(c * 255.0));
}

std::vector<unsigned char> encodePng(const Image& image, bool srgb) {
    std::vector<uint8_t> rgba(size_t(image.width) * image.height * 4);
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i) {
        for (int k = 0; k < 3; ++k)
            rgba[i * 4 + size_t(k)] = quantize(image.rgb[i * 3 + size_t(k)], srgb);
        rgba[i * 4 + 3] = 255;
    }
    std::vector<unsigned char> png;
    if (!stbi_write_png_to_func(appendBytes, &png, int(image.width), int(image.height), 4, rgba.data(),
                                int(image.width) * 4))
        throw Error("the PNG encoder failed");
    return png;
}

std::vector<unsigned char> encodePfm(const Image& image) {
    std::string header =
        "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n";
    std::vector<unsigned char> out(header.begin(), header.end());
    const size_t rowBytes = size_t(image.width) * 3 * 4;
    out.reserve(out.size() + rowBytes * image.height);
    // PFM stores the bottom row first; a negative scale means little-endian floats.
    for (uint32_t row = image.height; row-- > 0;) {
        const auto* p = reinterpret_cast<const unsigned char*>(image.at(0, row));
        out.insert(out.end(), p, p + rowBytes);
    }
    return out;
}

void writePng(const std::string& path, const Image& image, bool srgb) {
    writeFilesAtomically({{path, encodePng(image, srgb)}});
}

void writePfm(const std::string& path, const Image& image) {
    writeFilesAtomically({{path, encodePfm(image)}});
}

bool isPfm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[2] = {};
    in.read(magic, 2);
    return in && magic[0] == 'P' && (magic[1] == 'F' || magic[1] == 'f');
}

Image decodeImage(const std::string& name, const std::vector<unsigned char>& bytes) {
    if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == 'F' || bytes[1] == 'f'))
        return readPfm(name, bytes);
    return readPng(name, bytes);
}

Image readImage(const std::string& path) {
    return decodeImage(path, readUntrustedFile(path, kMaxInputFileBytes * 4));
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
