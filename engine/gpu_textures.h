#pragma once
// A scene's material textures on the device: each image with the mip levels the scene made for it (the same
// levels the reference samples), a sampler per texture from glTF's, and a 1x1 white texture in every unused
// slot of the shaders' texture array.
#include "scene.h"
#include "vk_resources.h"

#include <vector>

namespace pl {

struct GpuTextures {
    std::vector<Texture> images;     // one per distinct TextureLevels
    std::vector<VkSampler> samplers; // one per scene texture
    std::vector<uint32_t> imageOf;   // scene texture -> images index
    Texture white;
    VkSampler whiteSampler = VK_NULL_HANDLE;
};

GpuTextures uploadTextures(Context& ctx, const Scene& scene);
void destroyTextures(Context& ctx, GpuTextures& textures);

// The descriptor of the scene's texture `index`, or of white for -1.
VkDescriptorImageInfo textureDescriptor(const GpuTextures& textures, int index);

} // namespace pl
