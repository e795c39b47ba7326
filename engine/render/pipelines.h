#pragma once
// The pipeline library: set 0's and set 1's layouts, the pipeline layout, the pipeline cache and a pipeline
// per shading variant and specialization, built on first use. A renderer owns one or borrows one (`render
// --out-dir` draws many scenes with one); the descriptor tables here are the one list of the bindings.
#include "core/shading.h"
#include "render/effects.h"
#include "render/specialized_spirv.h"
#include "render/targets.h"
#include "shaderc/shader_variants.h"
#include "vulkan/vk_context.h"
#include "vulkan/vk_resources.h"

#include <map>
#include <string>
#include <vector>

namespace pl {

// A pipeline per shading variant and specialization; the uber pipeline has specialized = false.
struct PipelineKey {
    Interp interp = Interp::Smooth;
    Lighting lighting = Lighting::Fragment;
    Precision precision = Precision::Float32;
    bool specialized = true;
    uint32_t switches = 0, lightCount = 0;
    Specular specular = Specular::Blinn; // specialized pipelines only; the uber one reads the frame block
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    bool display = false;
    VkFormat displayFormat = kDisplayFormat; // display frames: the color target's (a swapchain's)
    bool writeIds = true;                    // the id target is written (not display, FrameSettings::ids)
    bool primitiveId = true;                 // ShaderKey::primitiveId
    bool blend = false;
    auto operator<=>(const PipelineKey&) const = default;
};

struct PipelineLibrary {
    Context* ctx = nullptr;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;         // set 0, per frame
    VkDescriptorSetLayout materialSetLayout = VK_NULL_HANDLE; // set 1, per material: its textures
    VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
    VkPipelineCache pipelineCache = VK_NULL_HANDLE;
    std::string pipelineCachePath;
    bool pipelineCacheDirty = false;
    size_t pipelineCacheRead = 0; // a hash of the bytes read at start: the same bytes are not written back
    SpecializedSpirvCache spirvCache; // in "spirv" beside the pipeline cache's file
    std::map<PipelineKey, VkPipeline> pipelines;
    // Each opaque pipeline's twin for blended draws (same variant, blending on, no depth or id writes).
    std::map<VkPipeline, VkPipeline> blendTwin;
    // Empty: pipelines come from the embedded SPIR-V; else compiled from here (after F5).
    std::string shaderDir;
    bool noperspectiveBySmooth = false; // noperspective carried by smooth (NoPerspectivePath, resolved)
};

// The layouts and the pipeline cache from disk (cachePath empty: $XDG_CACHE_HOME/phonglab or
// ~/.cache/phonglab; "-": none).
void createPipelineLibrary(PipelineLibrary& lib, Context& ctx, const std::string& cachePath,
                           NoPerspectivePath noperspective);
// Saves the cache and destroys the pipelines and layouts.
void destroyPipelineLibrary(PipelineLibrary& lib);

// Whether the device's own noperspective qualifier is wrong on triangles its clipper cuts: Mesa's lavapipe
// (22.3 gives wrong values past the frustum's sides and NaN where a triangle crosses the camera plane), so
// Auto carries noperspective by smooth there (docs/interpolation.md).
bool clipsNoPerspectiveWrongly(const Context& ctx);
bool noperspectiveBySmooth(const Context& ctx, NoPerspectivePath path);

// The switches a frame runs with: the effect set's, and the normal fallback under MSAA.
uint32_t switchesFor(const Effects& effects, const FrameSettings& settings);
// Which pipeline a frame needs: its variant, and either the scene's effect set or the uber pipeline.
PipelineKey pipelineKey(const FrameSettings& settings, const Effects& effects, Interp interp);
// The shader modules of a pipeline, as this library builds them (the viewer's F5 compiles the same).
ShaderKey shaderKey(const PipelineLibrary& lib, const PipelineKey& key, ShaderStage stage);
// Specializes a key's two modules, or reads and validates them from the folder beside the pipeline cache at
// `cachePath` (as createPipelineLibrary resolves it), without a device: for a thread that runs while the
// device starts (docs/specialization.md, "Ahead of the frame"). New modules go into the folder, and all
// into the cache returned, which a library adopts (adoptSpecializedSpirv). It assumes the embedded shaders
// and a device with gl_PrimitiveID; noperspective keys, whose modules depend on the driver, and uber keys
// are left alone.
SpecializedSpirvCache prespecializeModules(const std::string& cachePath, const PipelineKey& key);
// The pipeline for a key, built on first use; with its blending twin (blendTwin) when asked.
VkPipeline pipelineFor(PipelineLibrary& lib, const PipelineKey& key, bool withBlendTwin);
VkPipeline buildPipeline(PipelineLibrary& lib, const std::vector<uint32_t>& vertexSpirv,
                         const std::vector<uint32_t>& fragmentSpirv, const PipelineKey& key);
void savePipelineCache(PipelineLibrary& lib);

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
SpecializationConstants specializationConstants(const PipelineKey& key);
// The same, by constant_id, as a specialized pipeline's modules are compiled with (specialized_spirv.h).
std::vector<SpecConstantValue> specConstantValues(const PipelineKey& key);

// A pool for that many sets of each layout, sets from it, and their bindings written.
VkDescriptorPool createDescriptorPool(Context& ctx, uint32_t frameSets, uint32_t materialSets);
VkDescriptorSet allocateSet(Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout);
void writeImageBinding(Context& ctx, VkDescriptorSet set, uint32_t binding,
                       const VkDescriptorImageInfo& image);
void writeBufferBinding(Context& ctx, VkDescriptorSet set, uint32_t binding, const Buffer& buffer,
                        VkDeviceSize bytes);

} // namespace pl
