#pragma once
// Images in linear float RGB, row 0 at the top, and the files phonglab writes (docs/images.md).
#include <cstdint>
#include <string>
#include <vector>

namespace pl {

struct Image {
    uint32_t width = 0, height = 0;
    std::vector<float> rgb; // 3 floats per pixel, row-major, row 0 at the top

    Image() = default;
    Image(uint32_t w, uint32_t h) : width(w), height(h), rgb(size_t(w) * h * 3, 0.0f) {}
    float* at(uint32_t x, uint32_t y) { return &rgb[(size_t(y) * width + x) * 3]; }
    const float* at(uint32_t x, uint32_t y) const { return &rgb[(size_t(y) * width + x) * 3]; }
};

// The last check on every frame before it is written, shown side by side or compared: docs/lighting.md says
// no NaN or infinity ever reaches an output, so one that does is reported, never hidden or clamped away.
size_t countNonFinite(const Image& image);
// Throws pl::Error("WHAT: N of M channel values are not finite ...") when any is.
void requireFinite(const Image& image, const std::string& what);

// The bytes of the two file formats phonglab writes.
std::vector<unsigned char> encodePng(const Image& image, bool srgb = false);
std::vector<unsigned char> encodePfm(const Image& image);

// One file written through writeFilesAtomically (output_files.h): complete or not there at all.
void writePng(const std::string& path, const Image& image, bool srgb = false);
void writePfm(const std::string& path, const Image& image);

// 8-bit quantization of docs/images.md: round(clamp(c, 0, 1) * 255), optionally sRGB-encoded first.
uint8_t quantize(float linear, bool srgb);

// PNG (8-bit, values scaled to [0, 1]) or PFM (linear float), chosen by the file's contents. Sizes are
// checked against the bytes present before anything is allocated (docs/security.md).
Image readImage(const std::string& path);
// The same from the file's bytes; `name` stands for the file in errors.
Image decodeImage(const std::string& name, const std::vector<unsigned char>& bytes);
bool isPfm(const std::string& path);

// An 8-bit RGBA picture as a texture stores it, row 0 first (glTF's texture coordinate v = 0).
struct Rgba8Image {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;
};
// The largest texture phonglab decodes: 8192 x 8192 pixels (256 MiB of RGBA with its mipmaps), and at most
// 16384 on a side, the largest 2D image lavapipe makes (docs/security.md, "Textures"). Real models use 4096.
constexpr uint64_t kMaxTexturePixels = uint64_t(1) << 26;
constexpr uint64_t kMaxTextureSide = 16384;

// What a texture's header says, once its whole structure is checked: PNG chunks inside the file, JPEG
// segments inside the file with every Huffman table whole (docs/security.md).
struct TextureHeader {
    uint32_t width = 0, height = 0;
    bool emptyPngData = false; // an empty IDAT chunk, dropped before decoding
    bool sixteenBit = false;   // a PNG of 16-bit channels, which stb_image decodes as such before 8 bits
};
// Throws pl::Error("NAME: problem") for anything phonglab will not decode: not a PNG or JPEG, truncated,
// malformed, or over the size limits above.
TextureHeader readTextureHeader(const std::string& name, const std::vector<unsigned char>& bytes);
// A PNG or JPEG texture from its bytes, its header read first (readTextureHeader).
Rgba8Image decodeTexture(const std::string& name, const std::vector<unsigned char>& bytes);

// Statistics over a set of pixels (all, or those where mask is non-zero).
struct DiffStats {
    size_t compared = 0;       // pixels compared
    size_t over = 0;           // pixels with some channel differing by more than the limit
    double maxAbs = 0.0;       // largest channel difference
    double meanAbs = 0.0;      // mean channel difference
    double psnr = 0.0;         // dB against a peak of 1 (infinity when equal)
    double shareOver255 = 0.0; // share of compared pixels with a channel off by more than 1/255
};
DiffStats diffImages(const Image& a, const Image& b, double limit,
                     const std::vector<uint8_t>* mask = nullptr);

} // namespace pl
