#pragma once
// A scene's material textures on the device: each image with the mip levels the scene made for it (the same
// levels the reference samples), a sampler per texture from glTF's, and a 1x1 white texture in every unused
// slot of the shaders' texture array.
#include "scene/scene.h"
#include "vulkan/vk_resources.h"

#include <functional>
#include <vector>

namespace pl {

struct GpuTextures {
    std::vector<Texture> images;     // one per distinct TextureLevels
    std::vector<VkSampler> samplers; // one per scene texture
    std::vector<uint32_t> imageOf;   // scene texture -> images index
    Texture white;
    VkSampler whiteSampler = VK_NULL_HANDLE;
};

// `uploaded`, where given, is called with each image's levels once the device holds them (and never looks at
// them again): render frees them on the host then, image by image (docs/architecture.md, "Memory"). A CPU
// device takes its images in place where it can, unless `staged` (docs/architecture.md, "Memory").
GpuTextures uploadTextures(Context& ctx, const Scene& scene,
                           const std::function<void(const TextureLevels&)>& uploaded = {},
                           bool staged = false);

// Throws pl::Error("FILE: images[N]: texture WxH is larger than DEVICE allows (maxImageDimension2D M)") for
// the first texture past the device's limit: checked before any Vulkan object is made for them (the
// loader's own limits, image.h, are the device-independent ones; a device may allow less).
void requireTexturesFit(const Scene& scene, uint32_t maxImageDimension2D, const std::string& deviceName);
void destroyTextures(Context& ctx, GpuTextures& textures);

// The descriptor of the scene's texture `index`, or of white for -1.
VkDescriptorImageInfo textureDescriptor(const GpuTextures& textures, int index);

} // namespace pl
