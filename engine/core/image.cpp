#include "core/image.h"
#include "core/huge_pages.h"
#include "core/error.h"
#include "core/output_files.h"
#include "core/untrusted_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <zlib.h>

#include <cstdlib>

namespace {
// stb_image_write's PNG deflate, by zlib at its fastest level: about 5x faster at the same size (what
// stbi_write_png_to_func frees, it gets from malloc).
unsigned char* zlibCompress(unsigned char* data, int size, int* outSize, int) {
    uLongf capacity = compressBound(uLong(size));
    auto* out = static_cast<unsigned char*>(std::malloc(capacity));
    if (out && compress2(out, &capacity, data, uLong(size), Z_BEST_SPEED) != Z_OK) {
        std::free(out);
        return nullptr;
    }
    *outSize = int(capacity);
    return out;
}
} // namespace
#define STBIW_ZLIB_COMPRESS zlibCompress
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

const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

uint32_t be32(const std::vector<unsigned char>& b, size_t at) {
    return uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | b[at + 3];
}

bool isPng(const std::vector<unsigned char>& b) {
    return b.size() >= 8 && std::memcmp(b.data(), kPngSignature, 8) == 0;
}

bool isJpeg(const std::vector<unsigned char>& b) {
    return b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8;
}

std::string sizeText(uint64_t w, uint64_t h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

std::string limitsText() {
    return " is outside phonglab's limits (1 to " + std::to_string(kMaxTextureSide) + " a side, at most " +
           std::to_string(kMaxTexturePixels) + " pixels)";
}

// Walks a JPEG's segments as stb_image does: back to back up to the first scan, then entropy-coded data in
// which a marker is 0xFF followed by anything but 0x00, a fill byte or a restart. Debian 12's stb_image 2.27
// builds a Huffman table from 16 counts into room for 256 codes without checking their sum, and reads a
// table's counts past its segment's end when the segment is cut short (both write past its tables; stb 2.28
// checks the first). So every DHT segment must hold whole tables of at most 256 codes, exactly filling it,
// and no segment may run past the end of the file. Returns the problem, or "" when stb may see the stream.
std::string jpegProblem(const std::vector<unsigned char>& b) {
    size_t i = 2; // after SOI
    bool entropy = false, progressive = false;
    // The Huffman tables defined so far, [class: DC, AC][id]: stb_image 2.27 decodes a scan with a table
    // never defined from uninitialised memory, and reads past its values with it.
    bool defined[2][4] = {};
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
        if (m == 0xD9) return ""; // EOI
        if (entropy && m != 0xC4 && m != 0xDA && m != 0xDD && m != 0xDB && (m < 0xE0 || m > 0xEF) &&
            m != 0xFE && m != 0xDC)
            return ""; // a marker stb stops at
        if (i + 3 >= b.size()) return "a JPEG segment is cut off by the end of the file";
        const size_t length = size_t(b[i + 2]) << 8 | b[i + 3];
        if (length < 2) return "a JPEG segment declares a length under 2";
        if (i + 2 + length > b.size()) return "a JPEG segment runs past the end of the file";
        const size_t end = i + 2 + length;
        if (m == 0xC2) progressive = true;
        if (m == 0xC4) {
            for (size_t at = i + 4; at < end;) {
                if (at + 17 > end) return "a JPEG Huffman table is cut off by the end of its segment";
                size_t n = 0;
                for (size_t k = 0; k < 16; ++k)
                    n += b[at + 1 + k];
                if (n > 256) return "a JPEG Huffman table with more than 256 codes";
                if (at + 17 + n > end) return "a JPEG Huffman table's codes run past the end of its segment";
                const unsigned tableClass = b[at] >> 4, id = b[at] & 15;
                if (tableClass > 1 || id > 3)
                    return "a JPEG Huffman table of a class or id that does not exist";
                defined[tableClass][id] = true;
                at += 17 + n;
            }
        }
        if (m == 0xDA) {
            // The scan's components name their tables: each one the scan decodes with must be defined.
            const size_t count = i + 4 < end ? b[i + 4] : 0;
            if (i + 5 + 2 * count + 3 > end) return "a JPEG scan header is cut short";
            const unsigned start = b[i + 5 + 2 * count], approximationHigh = b[i + 7 + 2 * count] >> 4;
            const bool needsDc = !progressive || (start == 0 && approximationHigh == 0);
            const bool needsAc = !progressive || start > 0;
            for (size_t k = 0; k < count; ++k) {
                const unsigned tables = b[i + 6 + 2 * k], dc = tables >> 4, ac = tables & 15;
                if ((needsDc && (dc > 3 || !defined[0][dc])) || (needsAc && (ac > 3 || !defined[1][ac])))
                    return "a JPEG scan uses a Huffman table that is not defined";
            }
        }
        entropy = entropy || m == 0xDA;
        i = end;
    }
    return "";
}

// Walks a PNG's chunks: each must lie inside the file, IHDR first. Returns the problem or "", and sets
// `emptyData` when an IDAT chunk is empty (stb_image hands memcpy a null pointer for it).
std::string pngProblem(const std::vector<unsigned char>& b, bool& emptyData) {
    emptyData = false;
    size_t at = 8;
    bool first = true;
    while (at + 12 <= b.size()) {
        const uint64_t length = be32(b, at);
        if (length > 0x7FFFFFFFu) return "a PNG chunk declares over 2^31 bytes";
        if (at + 12 + length > b.size()) return "a PNG chunk runs past the end of the file";
        const bool ihdr = std::memcmp(&b[at + 4], "IHDR", 4) == 0;
        if (first && (!ihdr || length != 13)) return "a PNG must start with its 13-byte IHDR chunk";
        if (std::memcmp(&b[at + 4], "IDAT", 4) == 0 && length == 0) emptyData = true;
        if (std::memcmp(&b[at + 4], "IEND", 4) == 0) return "";
        first = false;
        at += 12 + length;
    }
    return first ? "a PNG without its IHDR chunk" : "";
}

// The same PNG, up to its IEND, without its empty IDAT chunks, which carry no data; chunks as pngProblem
// checked them.
std::vector<unsigned char> withoutEmptyData(const std::vector<unsigned char>& b) {
    std::vector<unsigned char> out(b.begin(), b.begin() + 8);
    out.reserve(b.size());
    for (size_t at = 8; at + 12 <= b.size();) {
        const size_t length = be32(b, at);
        if (length > b.size() - at - 12) break;
        if (!(length == 0 && std::memcmp(&b[at + 4], "IDAT", 4) == 0))
            out.insert(out.end(), b.begin() + long(at), b.begin() + long(at + 12 + length));
        if (std::memcmp(&b[at + 4], "IEND", 4) == 0) break;
        at += 12 + length;
    }
    return out;
}

// stb_image's decode of a stream the walkers above passed, without its empty IDAT chunks; the pixels are
// freed with the object. Throws pl::Error("NAME: not a readable KIND (stb's reason)").
struct StbPixels {
    unsigned char* data = nullptr;
    int width = 0, height = 0;
    StbPixels(const std::string& name, const char* kind, const std::vector<unsigned char>& bytes,
              bool emptyPngData, int channels) {
        std::vector<unsigned char> stripped;
        if (emptyPngData) stripped = withoutEmptyData(bytes);
        const std::vector<unsigned char>& input = emptyPngData ? stripped : bytes;
        int n = 0;
        data = stbi_load_from_memory(input.data(), int(input.size()), &width, &height, &n, channels);
        if (!data) {
            const char* reason = stbi_failure_reason();
            throw Error(name + ": not a readable " + kind + " (" +
                        (reason && *reason ? reason : "truncated or corrupt") + ")");
        }
    }
    ~StbPixels() { stbi_image_free(data); }
    StbPixels(const StbPixels&) = delete;
    StbPixels& operator=(const StbPixels&) = delete;
};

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
    if (bytes.size() < 26 || !isPng(bytes) || std::memcmp(&bytes[12], "IHDR", 4) != 0)
        throw Error(path + ": not a PNG or PFM image");
    const uint64_t w = be32(bytes, 16), h = be32(bytes, 20);
    if (w == 0 || h == 0 || w * h > kMaxReadPixels)
        throw Error(path + ": PNG size " + sizeText(w, h) + " is not in 1.." +
                    std::to_string(kMaxReadPixels) + " pixels");
    // Deflate packs at most 1032 bytes into one, so the pixels a file can really hold are bounded by its
    // size; stb_image would otherwise allocate for the header's claim first (the image fuzzer's find).
    static const int channelsOf[7] = {1, 0, 3, 1, 2, 0, 4}; // by PNG color type
    const unsigned bitDepth = bytes[24], colorType = bytes[25];
    const uint64_t channels = colorType < 7 && channelsOf[colorType] ? uint64_t(channelsOf[colorType]) : 4;
    const uint64_t rawBytes = h * (1 + (w * channels * std::max(bitDepth, 1u) + 7) / 8);
    if (rawBytes > 1032 * uint64_t(bytes.size()) + 65536)
        throw Error(path + ": PNG size " + sizeText(w, h) + " needs " + std::to_string(rawBytes) +
                    " bytes of pixels, more than its " + std::to_string(bytes.size()) +
                    " bytes can hold compressed");
    if (bytes.size() > size_t(std::numeric_limits<int>::max()))
        throw Error(path + ": PNG file is over 2 GiB");
    bool emptyData = false;
    if (std::string problem = pngProblem(bytes, emptyData); !problem.empty())
        throw Error(path + ": not a readable PNG (" + problem + ")");
    const StbPixels pixels(path, "PNG", bytes, emptyData, 3);
    Image img{uint32_t(pixels.width), uint32_t(pixels.height)};
    for (size_t i = 0; i < img.rgb.size(); ++i)
        img.rgb[i] = float(pixels.data[i] / 255.0);
    return img;
}

} // namespace

TextureHeader readTextureHeader(const std::string& name, const std::vector<unsigned char>& bytes) {
    if (bytes.empty()) throw Error(name + ": the image is empty");
    if (bytes.size() > size_t(std::numeric_limits<int>::max()))
        throw Error(name + ": the image is over 2 GiB");
    TextureHeader header;
    if (isJpeg(bytes)) {
        if (std::string problem = jpegProblem(bytes); !problem.empty())
            throw Error(name + ": not a readable image (" + problem + ")");
    } else if (isPng(bytes)) {
        if (std::string problem = pngProblem(bytes, header.emptyPngData); !problem.empty())
            throw Error(name + ": not a readable image (" + problem + ")");
        // The size from the IHDR first: stb_image refuses huge headers without saying why.
        const uint64_t pw = be32(bytes, 16), ph = be32(bytes, 20);
        header.sixteenBit = bytes[24] == 16; // IHDR's bit depth (pngProblem checked that IHDR is whole)
        if (pw == 0 || ph == 0 || pw > kMaxTextureSide || ph > kMaxTextureSide || pw * ph > kMaxTexturePixels)
            throw Error(name + ": image size " + sizeText(pw, ph) + limitsText());
    } else {
        throw Error(name + ": not a PNG or JPEG image phonglab can read");
    }
    int w = 0, h = 0, n = 0;
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n))
        throw Error(name + ": not a PNG or JPEG image phonglab can read");
    if (w <= 0 || h <= 0 || uint64_t(w) > kMaxTextureSide || uint64_t(h) > kMaxTextureSide ||
        uint64_t(w) * uint64_t(h) > kMaxTexturePixels)
        throw Error(name + ": image size " + sizeText(uint64_t(w), uint64_t(h)) + limitsText());
    // A PNG that claims more pixels than deflate can pack into its bytes is refused before decoding.
    if (isPng(bytes) && uint64_t(w) * uint64_t(h) > 1032 * uint64_t(bytes.size()) + 65536)
        throw Error(name + ": PNG size " + sizeText(uint64_t(w), uint64_t(h)) + " is more than its " +
                    std::to_string(bytes.size()) + " bytes can hold compressed");
    header.width = uint32_t(w);
    header.height = uint32_t(h);
    return header;
}

Rgba8Image decodeTexture(const std::string& name, const std::vector<unsigned char>& bytes) {
    const TextureHeader header = readTextureHeader(name, bytes);
    const StbPixels pixels(name, "image", bytes, header.emptyPngData, 4);
    Rgba8Image img;
    img.width = uint32_t(pixels.width);
    img.height = uint32_t(pixels.height);
    const size_t size = size_t(pixels.width) * size_t(pixels.height) * 4;
    resizeOnHugePages(img.rgba, size);
    std::memcpy(img.rgba.data(), pixels.data, size);
    return img;
}

uint8_t quantize(float linear, bool srgb) {
    const double c = std::isfinite(linear) ? std::clamp(double(linear), 0.0, 1.0) : 0.0;
    if (srgb) return uint8_t(std::lround(srgbEncode(c) * 255.0));
    // round(c * 255) without libm's call (a third of the PNG's encoding): a float's 24 bits times 255 are
    // exact in a double, and so is that product plus 1/2, so truncating it rounds half up as round() does.
    // Checked against std::lround for every float in [0, 1] once; tests/test_image.cpp holds the midpoints.
    return uint8_t(c * 255.0 + 0.5);
}

// One PNG filter for every row (Sub): stb's search for the best filter of each row took as long as the
// compression, for files a tenth larger at most (docs/bench.md, "Start-up").
const bool kPngFilterChosen = (stbi_write_force_png_filter = 1, true);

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
