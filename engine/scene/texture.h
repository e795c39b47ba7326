#pragma once
// Material textures as both renderers use them (docs/scenes.md, "Textures"): the decoded image with the mip
// levels phonglab makes for it, glTF's sampler, and the sampling rule the reference renderer follows, written
// from Vulkan's definitions (texel coordinates, wrap modes, sRGB decoding before filtering, level choice).
#include "core/image.h"

#include <glm/glm.hpp>

#include <memory>
#include <vector>

namespace pl {

enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };

struct Sampler {
    bool magLinear = true, minLinear = true;
    bool mipmaps = true, mipLinear = true; // without mipmaps, level 0 only
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    float anisotropy = 1.0f; // > 1: anisotropic filtering up to that ratio (the bench's axis; not in glTF)
};

// The samplers of the bench's texture-filtering axis (docs/bench.md): nearest, bilinear without mipmaps,
// trilinear, and trilinear with 16x anisotropy, each keeping the texture's wrap modes.
enum class Filtering { Nearest, Bilinear, Trilinear, Anisotropic };
Sampler withFiltering(Sampler s, Filtering f);

// glTF's sampler numbers (9728 NEAREST ... 9987 LINEAR_MIPMAP_LINEAR, 33071 CLAMP_TO_EDGE, 33648
// MIRRORED_REPEAT, 10497 REPEAT); -1 where the file says nothing: linear, trilinear, repeat.
Sampler samplerFromGltf(int magFilter, int minFilter, int wrapS, int wrapT);

// Level 0 is the image; each next level halves each side (at least 1), every texel the mean of the 2x2 (or
// fewer, at an odd edge) texels under it, averaged in linear light where the texture is sRGB, down to 1x1.
// Level 0 is the decoded image itself, shared by the color and the data chain of an image used as both.
struct TextureLevels {
    std::shared_ptr<const Rgba8Image> base;
    std::vector<Rgba8Image> mips; // levels 1, 2, ... down to 1x1
    bool srgb = true;             // base color and emissive; false for data such as occlusion
    std::string name;             // the image as errors name it: "FILE: images[N]"

    size_t count() const { return 1 + mips.size(); }
    const Rgba8Image& level(size_t i) const { return i == 0 ? *base : mips[i - 1]; }
};
TextureLevels buildMipChain(std::shared_ptr<const Rgba8Image> base, bool srgb, const std::string& name);

// The sRGB byte of a linear value, round(clamp(encode(c), 0, 1) * 255), by the formula: what buildMipChain's
// table gives for every value (tests/test_image.cpp).
uint8_t srgbByteByFormula(double linear);

// The most texels a scene's textures may hold decoded: every source image once (a 16-bit PNG three a pixel)
// and every further level 0 (a second color space, a derived texture's own): 512 MiB, checked from each
// image's header before it is decoded (scene_textures.h, docs/security.md).
constexpr uint64_t kMaxSceneTextureTexels = uint64_t(1) << 27;

struct SceneTexture {
    std::shared_ptr<const TextureLevels> image;
    Sampler sampler;
};

// Linear RGBA of the texture at (u, v) for a level of detail lod (log2 of texels per pixel), as Vulkan
// defines it: magnification at lod <= 0, the filters and wrap modes of the sampler, sRGB texels decoded
// before they are filtered.
glm::dvec4 sampleTexture(const SceneTexture& texture, glm::dvec2 uv, double lod);

} // namespace pl
