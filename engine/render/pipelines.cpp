#include "render/pipelines.h"

#include "vulkan/graphics_pipeline.h"
#include "core/error.h"
#include "core/output_files.h"
#include "core/untrusted_file.h"
#include "render/material_textures.h"
#include "render/specialized_spirv.h"
#include "render/vertex_format.h"
#include "../../shaders/shared_types.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string_view>

namespace pl {

// Set 0, once: the binding numbers are shaders/shared_types.h's, and tests/test_layout.cpp checks this list
// against the shaders' own bindings by reflection.
const std::vector<SetBinding> kSetBindings = {
    {PL_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
    {PL_BINDING_LIGHTS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
    {PL_BINDING_LIGHT_LISTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1},
    {PL_BINDING_DIAGNOSTICS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1},
    {PL_BINDING_FACE_NORMALS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1},
    {PL_BINDING_SCENE_TRIANGLES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1},
};

// Set 1, from the material textures' table: one combined image sampler each.
const std::vector<SetBinding> kMaterialSetBindings = [] {
    std::vector<SetBinding> bindings;
    for (const MaterialTexture& t : kMaterialTextures)
        bindings.push_back({t.binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1});
    std::sort(bindings.begin(), bindings.end(),
              [](const SetBinding& a, const SetBinding& b) { return a.binding < b.binding; });
    return bindings;
}();

// One entry per constant_id of shaders/interface.glsl, in id order, each at its member of
// SpecializationConstants; tests/test_layout.cpp checks the ids and types against the GLSL.
const std::vector<VkSpecializationMapEntry> kSpecializationEntries = {
    {PL_CONSTANT_SPECIALIZED, offsetof(SpecializationConstants, specialized), sizeof(VkBool32)},
    {PL_CONSTANT_LIGHT_COUNT, offsetof(SpecializationConstants, lightCount), sizeof(int32_t)},
    {PL_CONSTANT_EFFECTS, offsetof(SpecializationConstants, effects), sizeof(int32_t)},
    {PL_CONSTANT_WRITE_IDS, offsetof(SpecializationConstants, writeIds), sizeof(VkBool32)},
    {PL_CONSTANT_SPECULAR, offsetof(SpecializationConstants, specular), sizeof(int32_t)},
};

namespace {

std::string defaultCachePath() {
    std::filesystem::path base;
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        base = xdg;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = std::filesystem::path(home) / ".cache";
    else
        return "";
    return (base / "phonglab" / "pipelines.bin").string();
}

std::string spirvCacheDir(const std::string& pipelineCachePath) {
    return pipelineCachePath.empty()
               ? ""
               : (std::filesystem::path(pipelineCachePath).parent_path() / "spirv").string();
}

std::string resolvedCachePath(const std::string& path) {
    return path.empty() ? defaultCachePath() : path == "-" ? "" : path;
}

// The cache file is only a hint: anything wrong with it (not a regular file, over the cap, another driver's
// header) costs a rebuild of the pipelines, never the command.
std::vector<unsigned char> readPipelineCache(const Context& ctx, const std::string& path) {
    constexpr uint64_t kMaxCacheBytes = uint64_t(64) << 20;
    if (path.empty()) return {};
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return {}; // the first run
    std::vector<unsigned char> data;
    try {
        data = readUntrustedFile(path, kMaxCacheBytes);
    } catch (const Error& e) {
        warn(std::string(e.what()) + "; the pipeline cache is ignored");
        return {};
    }
    // VkPipelineCacheHeaderVersionOne: header size, version, vendor, device, the driver's cache UUID.
    VkPipelineCacheHeaderVersionOne header{};
    bool valid = data.size() >= sizeof header;
    if (valid) {
        std::memcpy(&header, data.data(), sizeof header);
        valid = header.headerSize >= sizeof header && header.headerSize <= data.size() &&
                header.headerVersion == VK_PIPELINE_CACHE_HEADER_VERSION_ONE;
    }
    if (!valid) {
        warn(path + ": not a Vulkan pipeline cache; it is ignored and will be rewritten");
        return {};
    }
    if (header.vendorID != ctx.properties.vendorID || header.deviceID != ctx.properties.deviceID ||
        std::memcmp(header.pipelineCacheUUID, ctx.properties.pipelineCacheUUID, VK_UUID_SIZE) != 0)
        return {}; // another driver's cache: rewritten for this one, as every driver does
    return data;
}

} // namespace

static VkDescriptorSetLayout createSetLayout(Context& ctx, const std::vector<SetBinding>& table,
                                             VkShaderStageFlags stages) {
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    for (const SetBinding& b : table)
        bindings.push_back({b.binding, b.type, b.count, stages, nullptr});
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = uint32_t(bindings.size());
    setInfo.pBindings = bindings.data();
    VkDescriptorSetLayout layout;
    PL_VK(vkCreateDescriptorSetLayout(ctx.device, &setInfo, nullptr, &layout));
    return layout;
}

namespace {

void createLayouts(PipelineLibrary& lib) {
    Context& ctx = *lib.ctx;
    lib.setLayout =
        createSetLayout(ctx, kSetBindings, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);
    lib.materialSetLayout = createSetLayout(ctx, kMaterialSetBindings, VK_SHADER_STAGE_FRAGMENT_BIT);
    VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                             sizeof(gpu::MaterialPush)};
    VkDescriptorSetLayout layouts[2] = {lib.setLayout, lib.materialSetLayout};
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.setLayoutCount = 2;
    layoutInfo.pSetLayouts = layouts;
    layoutInfo.pushConstantRangeCount = 1;
    layoutInfo.pPushConstantRanges = &push;
    PL_VK(vkCreatePipelineLayout(ctx.device, &layoutInfo, nullptr, &lib.pipelineLayout));
}

// Drivers check the cache's header and ignore data from another driver or version.
void openPipelineCache(PipelineLibrary& lib, const std::string& path) {
    Context& ctx = *lib.ctx;
    lib.pipelineCachePath = resolvedCachePath(path);
    lib.spirvCache.dir = spirvCacheDir(lib.pipelineCachePath);
    std::vector<unsigned char> cacheData = readPipelineCache(ctx, lib.pipelineCachePath);
    lib.pipelineCacheRead = std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(cacheData.data()), cacheData.size()));
    VkPipelineCacheCreateInfo cacheInfo{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    cacheInfo.initialDataSize = cacheData.size();
    cacheInfo.pInitialData = cacheData.data();
    if (vkCreatePipelineCache(ctx.device, &cacheInfo, nullptr, &lib.pipelineCache) != VK_SUCCESS) {
        cacheInfo.initialDataSize = 0;
        PL_VK(vkCreatePipelineCache(ctx.device, &cacheInfo, nullptr, &lib.pipelineCache));
    }
}

} // namespace

void createPipelineLibrary(PipelineLibrary& lib, Context& ctx, const std::string& cachePath,
                           NoPerspectivePath noperspective) {
    lib.ctx = &ctx;
    lib.noperspectiveBySmooth = noperspectiveBySmooth(ctx, noperspective);
    createLayouts(lib);
    openPipelineCache(lib, cachePath);
}

void destroyPipelineLibrary(PipelineLibrary& lib) {
    if (!lib.ctx) return;
    VkDevice device = lib.ctx->device;
    savePipelineCache(lib);
    for (auto& [key, p] : lib.pipelines)
        vkDestroyPipeline(device, p, nullptr);
    lib.pipelines.clear();
    lib.blendTwin.clear();
    if (lib.pipelineCache) vkDestroyPipelineCache(device, lib.pipelineCache, nullptr);
    if (lib.pipelineLayout) vkDestroyPipelineLayout(device, lib.pipelineLayout, nullptr);
    if (lib.setLayout) vkDestroyDescriptorSetLayout(device, lib.setLayout, nullptr);
    if (lib.materialSetLayout) vkDestroyDescriptorSetLayout(device, lib.materialSetLayout, nullptr);
    lib = PipelineLibrary{};
}

VkDescriptorPool createDescriptorPool(Context& ctx, uint32_t frameSets, uint32_t materialSets) {
    std::vector<VkDescriptorPoolSize> sizes;
    for (const SetBinding& b : kSetBindings)
        sizes.push_back({b.type, b.count * frameSets});
    if (materialSets > 0) // a scene without materials has no set 1
        for (const SetBinding& b : kMaterialSetBindings)
            sizes.push_back({b.type, b.count * materialSets});
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = frameSets + materialSets;
    poolInfo.poolSizeCount = uint32_t(sizes.size());
    poolInfo.pPoolSizes = sizes.data();
    VkDescriptorPool pool;
    PL_VK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &pool));
    return pool;
}

VkDescriptorSet allocateSet(Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    VkDescriptorSet set;
    PL_VK(vkAllocateDescriptorSets(ctx.device, &alloc, &set));
    return set;
}

void writeImageBinding(Context& ctx, VkDescriptorSet set, uint32_t binding,
                       const VkDescriptorImageInfo& image) {
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    write.pImageInfo = &image;
    vkUpdateDescriptorSets(ctx.device, 1, &write, 0, nullptr);
}

void writeBufferBinding(Context& ctx, VkDescriptorSet set, uint32_t binding, const Buffer& buffer,
                        VkDeviceSize bytes) {
    VkDescriptorBufferInfo info{buffer.buffer, 0, bytes};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = kSetBindings.at(binding).type;
    write.pBufferInfo = &info;
    vkUpdateDescriptorSets(ctx.device, 1, &write, 0, nullptr);
}

// The switches a frame runs with. With MSAA a fragment is shaded at the pixel center even where only some
// samples are covered, so its normal is extrapolated beyond the triangle and can vanish whatever the
// vertices.
uint32_t switchesFor(const Effects& effects, const FrameSettings& settings) {
    return effects.switches | (settings.msaa > 1 ? uint32_t(PL_EFFECT_NORMAL_FALLBACK) : 0u);
}

PipelineKey pipelineKey(const FrameSettings& settings, const Effects& effects, Interp interp) {
    PipelineKey key;
    key.interp = interp;
    key.lighting = settings.variant.lighting;
    key.precision = settings.variant.precision;
    key.specialized = !settings.uber;
    key.samples = settings.msaa >= 4 ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT;
    key.display = settings.display;
    const uint32_t switches = switchesFor(effects, settings);
    key.writeIds = !settings.display && settings.ids;
    key.primitiveId = key.writeIds || (switches & PL_EFFECT_NORMAL_FALLBACK) != 0;
    if (key.specialized) {
        key.switches = switches;
        key.lightCount = effects.lightCount;
        key.specular = settings.variant.specular;
    }
    return key;
}

SpecializationConstants specializationConstants(const PipelineKey& key) {
    // The uber pipeline passes the defaults of shaders/interface.glsl for all but the targets' one (not
    // specialized, so every effect compiled in; which of them run, the light count and the specular model it
    // reads from the frame's uniforms).
    return {key.specialized, int32_t(key.lightCount), key.specialized ? int32_t(key.switches) : PL_EFFECT_ALL,
            key.writeIds, key.specular == Specular::Phong ? PL_SPECULAR_PHONG : PL_SPECULAR_BLINN};
}

std::vector<SpecConstantValue> specConstantValues(const PipelineKey& key) {
    const SpecializationConstants constants = specializationConstants(key);
    std::vector<SpecConstantValue> values;
    for (const VkSpecializationMapEntry& e : kSpecializationEntries) {
        uint32_t bits;
        std::memcpy(&bits, reinterpret_cast<const char*>(&constants) + e.offset, sizeof bits);
        values.push_back({e.constantID, bits});
    }
    return values;
}

VkPipeline buildPipeline(PipelineLibrary& r, const std::vector<uint32_t>& vs, const std::vector<uint32_t>& fs,
                         const PipelineKey& key) {
    const SpecializationConstants constants = specializationConstants(key);
    VkSpecializationInfo specialization{uint32_t(kSpecializationEntries.size()),
                                        kSpecializationEntries.data(), sizeof constants, &constants};
    // A specialized pipeline's modules come with their constants compiled out (specialized_spirv.h); the uber
    // pipeline's keep theirs, every effect in, for the driver to specialize.
    const std::vector<uint32_t>* sources[2] = {&vs, &fs};
    const std::vector<uint32_t>* modules[2] = {&vs, &fs};
    const std::vector<SpecConstantValue> values =
        key.specialized ? specConstantValues(key) : std::vector<SpecConstantValue>{};
    if (key.specialized)
        for (int i = 0; i < 2; ++i)
            modules[i] = &specializedSpirv(r.spirvCache, *sources[i], values);
    VkPipelineColorBlendAttachmentState blend[2] = {};
    for (auto& b : blend)
        b.colorWriteMask = 0xF;
    if (!key.writeIds) blend[1].colorWriteMask = 0; // a frame nothing reads the ids of (FrameSettings::ids)
    if (key.blend) {
        // "Over": color = a src + (1 - a) dst; the target's alpha stays 1 (opaque behind everything).
        blend[0].blendEnable = VK_TRUE;
        blend[0].srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
        blend[0].dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        blend[0].colorBlendOp = VK_BLEND_OP_ADD;
        blend[0].srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
        blend[0].dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        blend[0].alphaBlendOp = VK_BLEND_OP_ADD;
        blend[1].colorWriteMask = 0;
    }
    const size_t attachments = key.display ? 1 : 2;
    const VkFormat colorFormats[2] = {key.display ? key.displayFormat : kColorFormat, kIdFormat};
    const VkDynamicState dynamicStates[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                                            VK_DYNAMIC_STATE_CULL_MODE,
                                            VK_DYNAMIC_STATE_VERTEX_INPUT_BINDING_STRIDE};
    GraphicsPipelineDesc desc;
    desc.vertexSpirv = modules[0];
    desc.fragmentSpirv = modules[1];
    desc.specialization = key.specialized ? nullptr : &specialization;
    desc.bindings = kVertexBindings;
    desc.attributes = kVertexAttributes;
    desc.colorFormats = {colorFormats, attachments};
    desc.blend = {blend, attachments};
    desc.depthFormat = kDepthFormat;
    // Blended draws test against the opaque depth but do not write it, and leave the id of what is behind.
    desc.depthWrite = !key.blend;
    desc.samples = key.samples;
    desc.dynamicStates = dynamicStates;
    desc.layout = r.pipelineLayout;
    desc.cache = r.pipelineCache;
    VkPipeline pipeline = VK_NULL_HANDLE;
    try {
        pipeline = createGraphicsPipeline(*r.ctx, desc);
    } catch (const Error& e) {
        // A module read from the specialized-SPIR-V folder, valid but not what the driver takes: its file
        // goes and the module is specialized again from the uber-shader, so that no file fails a run twice.
        bool dropped = false;
        for (const auto* source : sources)
            dropped =
                (key.specialized && dropReadSpecializedSpirv(r.spirvCache, *source, values, e.what())) ||
                dropped;
        if (!dropped) throw;
        desc.vertexSpirv = &specializedSpirv(r.spirvCache, vs, values);
        desc.fragmentSpirv = &specializedSpirv(r.spirvCache, fs, values);
        pipeline = createGraphicsPipeline(*r.ctx, desc);
    }
    r.pipelineCacheDirty = true;
    return pipeline;
}

bool clipsNoPerspectiveWrongly(const Context& ctx) {
    return ctx.driverId == VK_DRIVER_ID_MESA_LLVMPIPE;
}

bool noperspectiveBySmooth(const Context& ctx, NoPerspectivePath path) {
    return path == NoPerspectivePath::SmoothOverW ||
           (path == NoPerspectivePath::Auto && clipsNoPerspectiveWrongly(ctx));
}

namespace {

ShaderKey shaderKeyOn(const PipelineKey& key, ShaderStage stage, bool bySmooth) {
    ShaderKey k{stage, key.interp, key.lighting, key.precision};
    k.noperspectiveBySmooth = key.interp == Interp::NoPerspective && bySmooth;
    k.primitiveId = stage == ShaderStage::Vertex || key.primitiveId;
    return k;
}

std::vector<uint32_t> embeddedSpirv(const ShaderKey& key) {
    const EmbeddedSpirv* m = findEmbeddedSpirv(shaderModuleName(key));
    if (!m) throw Error("no SPIR-V for " + shaderModuleName(key));
    return std::vector<uint32_t>(m->words, m->words + m->wordCount);
}

} // namespace

SpecializedSpirvCache prespecializeModules(const std::string& cachePath, const PipelineKey& key) {
    SpecializedSpirvCache cache;
    cache.dir = spirvCacheDir(resolvedCachePath(cachePath));
    if (!key.specialized || key.interp == Interp::NoPerspective) return cache;
    const std::vector<SpecConstantValue> values = specConstantValues(key);
    for (ShaderStage stage : {ShaderStage::Vertex, ShaderStage::Fragment})
        specializedSpirv(cache, embeddedSpirv(shaderKeyOn(key, stage, false)), values);
    return cache;
}

ShaderKey shaderKey(const PipelineLibrary& r, const PipelineKey& key, ShaderStage stage) {
    ShaderKey k = shaderKeyOn(key, stage, r.noperspectiveBySmooth);
    // Shaders from disk (after F5) name their triangle where the device can: an edited one may read it
    // anywhere.
    k.primitiveId = k.primitiveId || (!r.shaderDir.empty() && r.ctx->primitiveIds);
    if (stage == ShaderStage::Fragment && key.primitiveId && !r.ctx->primitiveIds)
        throw Error(
            std::string(r.ctx->properties.deviceName) +
            " lacks geometryShader: this frame needs triangle ids (gl_PrimitiveID), which only frames "
            "at a fixed exposure without MSAA, in scenes whose normals cannot vanish, do without");
    return k;
}

VkPipeline pipelineFor(PipelineLibrary& r, const PipelineKey& key, bool withBlendTwin) {
    if (auto it = r.pipelines.find(key); it != r.pipelines.end()) return it->second;
    if ((key.precision == Precision::Float16 && !r.ctx->shaderFloat16) ||
        (key.precision == Precision::Float64 && !r.ctx->shaderFloat64))
        throw Error(std::string(r.ctx->properties.deviceName) + " has no " + name(key.precision) +
                    " shader arithmetic");
    auto spirv = [&](ShaderStage stage) {
        ShaderKey sk = shaderKey(r, key, stage);
        if (!r.shaderDir.empty()) {
            CompiledShader c = compileShader(shaderSource(r.shaderDir, sk));
            if (!c.ok()) throw Error(c.errors);
            return c.spirv;
        }
        return embeddedSpirv(sk);
    };
    std::vector<uint32_t> vs = spirv(ShaderStage::Vertex), fs = spirv(ShaderStage::Fragment);
    VkPipeline p = buildPipeline(r, vs, fs, key);
    r.pipelines[key] = p;
    // A scene with blended draws gets each opaque pipeline's blending twin with it.
    if (!key.blend && withBlendTwin) {
        PipelineKey twin = key;
        twin.blend = true;
        VkPipeline b = buildPipeline(r, vs, fs, twin);
        r.pipelines[twin] = b;
        r.blendTwin[p] = b;
    }
    return p;
}

void savePipelineCache(PipelineLibrary& r) {
    if (r.pipelineCachePath.empty() || !r.pipelineCacheDirty) return;
    size_t size = 0;
    if (vkGetPipelineCacheData(r.ctx->device, r.pipelineCache, &size, nullptr) != VK_SUCCESS || size == 0)
        return;
    std::string data(size, '\0');
    if (vkGetPipelineCacheData(r.ctx->device, r.pipelineCache, &size, data.data()) != VK_SUCCESS) return;
    // What it read (lavapipe's cache holds its header alone): nothing to write.
    if (std::hash<std::string_view>{}(std::string_view(data.data(), size)) == r.pipelineCacheRead) return;
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(r.pipelineCachePath).parent_path(), ec);
    try {
        writeFilesAtomically({{r.pipelineCachePath, std::vector<unsigned char>(
                                                        data.begin(), data.begin() + std::ptrdiff_t(size))}});
    } catch (const Error&) {
        return; // a cache that cannot be written only costs time on the next run
    }
    r.pipelineCacheDirty = false;
}

} // namespace pl
