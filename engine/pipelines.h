#pragma once
// Layouts, pipelines and the pipeline cache (engine/pipelines.cpp): what renderer.cpp builds its frames
// with. The public entry points (pipelineFor, pipelineKey, effectsOf, ...) are declared in renderer.h; these
// are the renderer's own.
#include "renderer.h"

namespace pl {

struct SetBinding {
    uint32_t binding;
    VkDescriptorType type;
    uint32_t count;
};
// Set 0's bindings (per frame) and set 1's (per material), each indexed by binding number.
extern const std::vector<SetBinding> kSetBindings;
extern const std::vector<SetBinding> kMaterialSetBindings;

// The specialization constants' values, and where each constant_id finds its own.
struct SpecializationConstants {
    VkBool32 specialized;
    int32_t lightCount, effects;
    VkBool32 writeIds;
    int32_t specular;
};
extern const std::vector<VkSpecializationMapEntry> kSpecializationEntries;

// Set 0's and set 1's layouts from their tables, and the pipeline layout with the material push constants.
void createLayouts(Renderer& r);
// A pool for that many sets of each layout.
void createDescriptorPool(Renderer& r, uint32_t frameSets, uint32_t materialSets);
VkDescriptorSet allocateSet(Renderer& r, VkDescriptorSetLayout layout);
void writeImageBinding(Renderer& r, VkDescriptorSet set, uint32_t binding,
                       const VkDescriptorImageInfo& image);
void writeBufferBinding(Renderer& r, VkDescriptorSet set, uint32_t binding, const Buffer& buffer,
                        VkDeviceSize bytes);

// The pipeline cache from disk (path empty: the default; "-": none), or an empty one.
void openPipelineCache(Renderer& r, const std::string& path);

// The switches a frame runs with: the effect set's, and the normal fallback under MSAA.
uint32_t switchesFor(const Effects& effects, const FrameSettings& settings);

} // namespace pl
