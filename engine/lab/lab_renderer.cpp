#include "lab/lab_renderer.h"

#include "lab/lab_reference.h"

#include "core/error.h"
#include "render/camera_matrices.h"
#include "vulkan/graphics_pipeline.h"

#include <cstdio>
#include <cstring>

namespace pl {
namespace {

// The framework's vertex: what a lab vertex shader's inputs read, by name or by the framework's location.
struct LabVertex {
    float position[3]; // object space: the world less the draw's center
    float normal[3];   // world (Model only translates)
    float texCoord[2];
    float color[3];
};

struct LabAttribute {
    const char* name;
    uint32_t location; // the framework's
    VkFormat format;
    uint32_t offset;
    int glType; // the type it holds; a shader may read fewer or more float components
};
constexpr LabAttribute kLabAttributes[] = {
    {"v_position", 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LabVertex, position), 0x8B51},
    {"v_normal", 1, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LabVertex, normal), 0x8B51},
    {"v_texture_coord", 2, VK_FORMAT_R32G32_SFLOAT, offsetof(LabVertex, texCoord), 0x8B50},
    {"v_color", 3, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LabVertex, color), 0x8B51},
};

bool isFloatType(int glType) {
    return glType == 0x1406 || glType == 0x8B50 || glType == 0x8B51 || glType == 0x8B52;
}

// Each vertex input of the program fed from the attribute of its name, or else of its location.
std::vector<VkVertexInputAttributeDescription> vertexAttributes(const LabProgram& program,
                                                                uint32_t maxAttributes) {
    std::vector<VkVertexInputAttributeDescription> out;
    const std::string file = program.dir + "/" + kLabVertexFile;
    for (const LabInput& in : program.inputs) {
        const LabAttribute* source = nullptr;
        for (const LabAttribute& a : kLabAttributes)
            if (in.name == a.name) source = &a;
        for (const LabAttribute& a : kLabAttributes)
            if (!source && in.location == a.location) source = &a;
        if (!source)
            throw Error(file + ": input '" + in.name + "' at location " + std::to_string(in.location) +
                        ": phonglab feeds v_position (0), v_normal (1), v_texture_coord (2) and v_color (3)");
        if (in.location >= maxAttributes)
            throw Error(file + ": input '" + in.name + "' at location " + std::to_string(in.location) +
                        ": the device has " + std::to_string(maxAttributes) + " vertex input locations");
        if (!isFloatType(in.glType))
            throw Error(file + ": input '" + in.name + "' is " + glTypeName(in.glType) +
                        "; phonglab feeds floats");
        out.push_back({in.location, 0, source->format, source->offset});
    }
    return out;
}

VkPipeline buildLabPipeline(LabRenderer& r, const LabProgram& program) {
    Context& ctx = *r.ctx;
    std::vector<VkVertexInputAttributeDescription> attributes =
        vertexAttributes(program, ctx.properties.limits.maxVertexInputAttributes);
    const VkVertexInputBindingDescription binding{0, sizeof(LabVertex), VK_VERTEX_INPUT_RATE_VERTEX};
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = 0xF;
    const VkDynamicState dynamicStates[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                                            VK_DYNAMIC_STATE_CULL_MODE};
    GraphicsPipelineDesc desc;
    desc.vertexSpirv = &program.vertexSpirv;
    desc.fragmentSpirv = &program.fragmentSpirv;
    desc.bindings = {&binding, 1};
    desc.attributes = attributes;
    desc.colorFormats = {&r.colorFormat, 1};
    desc.blend = {&blend, 1};
    desc.depthFormat = kDepthFormat;
    desc.dynamicStates = dynamicStates;
    desc.layout = r.pipelineLayout;
    return createGraphicsPipeline(ctx, desc);
}

// The scene's triangles in each draw's object space, de-indexed (a lab scene is small, and a corner whose
// normal vanishes takes its triangle's face normal), and the draws.
void uploadGeometry(LabRenderer& r, const Scene& scene) {
    std::vector<LabVertex> vertices(scene.indices.size());
    for (const Draw& d : scene.draws) {
        const glm::dvec3 center = labDrawCenter(scene, d);
        for (uint32_t c = d.firstIndex; c < d.firstIndex + d.indexCount; ++c) {
            const uint32_t v = scene.indices[c];
            LabVertex& out = vertices[c];
            glm::dvec3 p = scene.positions[v] - center;
            glm::dvec3 n = glm::length(scene.normals[v]) < 1e-6 ? scene.faceNormals[c / 3] : scene.normals[v];
            for (int k = 0; k < 3; ++k) {
                out.position[k] = float(p[k]);
                out.normal[k] = float(n[k]);
                out.color[k] = float(scene.color(v)[k]);
            }
            for (int k = 0; k < 2; ++k)
                out.texCoord[k] = scene.texCoords.empty() ? 0.0f : float(scene.texCoords[v][k]);
        }
        const Material& m = scene.materials.at(d.material);
        r.draws.push_back({d.firstIndex, d.indexCount, center, labMaterial(m),
                           VkCullModeFlags(m.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT)});
    }
    const VkDeviceSize bytes = std::max<VkDeviceSize>(vertices.size() * sizeof(LabVertex), sizeof(LabVertex));
    r.vertices = createHostBuffer(*r.ctx, bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    if (!vertices.empty())
        std::memcpy(r.vertices.mapped, vertices.data(), vertices.size() * sizeof(LabVertex));
}

} // namespace

void createLabRenderer(LabRenderer& r, Context& ctx, const Scene& scene, VkFormat colorFormat,
                       uint32_t framesInFlight) {
    r.ctx = &ctx;
    r.colorFormat = colorFormat;
    // Set 0, binding 0: the default uniform block, one slice per draw at a dynamic offset.
    VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER_DYNAMIC, 1,
                                         VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = 1;
    setInfo.pBindings = &binding;
    PL_VK(vkCreateDescriptorSetLayout(ctx.device, &setInfo, nullptr, &r.setLayout));
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.setLayoutCount = 1;
    layoutInfo.pSetLayouts = &r.setLayout;
    PL_VK(vkCreatePipelineLayout(ctx.device, &layoutInfo, nullptr, &r.pipelineLayout));
    uploadGeometry(r, scene);
    r.perFrame.resize(framesInFlight);
}

// What setLabProgram replaces as a whole: made beside the old ones, swapped in only once all exist.
struct ProgramResources {
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    std::vector<LabRenderer::FrameUniforms> perFrame;
};

void destroyProgramResources(Context& ctx, ProgramResources& p) {
    for (LabRenderer::FrameUniforms& f : p.perFrame)
        destroyBuffer(ctx, f.block);
    if (p.pool) vkDestroyDescriptorPool(ctx.device, p.pool, nullptr);
    if (p.pipeline) vkDestroyPipeline(ctx.device, p.pipeline, nullptr);
    p = {};
}

void setLabProgram(LabRenderer& r, LabProgram program, LabBindings bindings) {
    Context& ctx = *r.ctx;
    if (program.blockSize > ctx.properties.limits.maxUniformBufferRange)
        throw Error(program.dir + ": the uniforms take " + std::to_string(program.blockSize) +
                    " bytes; the device's uniform buffers hold " +
                    std::to_string(ctx.properties.limits.maxUniformBufferRange));
    // The uniform slices for this program's block, one per draw at a dynamic offset (32 bits).
    const VkDeviceSize align =
        std::max<VkDeviceSize>(ctx.properties.limits.minUniformBufferOffsetAlignment, 16);
    const VkDeviceSize block = std::max<VkDeviceSize>(program.blockSize, 16);
    const VkDeviceSize sliceBytes = (block + align - 1) / align * align;
    const VkDeviceSize bufferBytes = sliceBytes * std::max<size_t>(r.draws.size(), 1);
    if (bufferBytes > UINT32_MAX)
        throw Error(program.dir + ": the uniforms of " + std::to_string(r.draws.size()) +
                    " draws take more than 4 GiB");
    const uint32_t frames = uint32_t(r.perFrame.size());
    ProgramResources next;
    try {
        next.pipeline = buildLabPipeline(r, program);
        VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER_DYNAMIC, frames};
        VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        poolInfo.maxSets = frames;
        poolInfo.poolSizeCount = 1;
        poolInfo.pPoolSizes = &poolSize;
        PL_VK(vkCreateDescriptorPool(ctx.device, &poolInfo, nullptr, &next.pool));
        next.perFrame.resize(frames);
        for (LabRenderer::FrameUniforms& f : next.perFrame) {
            f.block = createHostBuffer(ctx, bufferBytes, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
            VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
            alloc.descriptorPool = next.pool;
            alloc.descriptorSetCount = 1;
            alloc.pSetLayouts = &r.setLayout;
            PL_VK(vkAllocateDescriptorSets(ctx.device, &alloc, &f.set));
            VkDescriptorBufferInfo info{f.block.buffer, 0, block};
            VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            write.dstSet = f.set;
            write.descriptorCount = 1;
            write.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER_DYNAMIC;
            write.pBufferInfo = &info;
            vkUpdateDescriptorSets(ctx.device, 1, &write, 0, nullptr);
        }
    } catch (...) {
        destroyProgramResources(ctx, next); // the program before stays whole
        throw;
    }
    vkDeviceWaitIdle(ctx.device); // the old pipeline and buffers may be in a frame still in flight
    ProgramResources old{r.pipeline, r.descriptorPool, std::move(r.perFrame)};
    destroyProgramResources(ctx, old);
    r.pipeline = next.pipeline;
    r.descriptorPool = next.pool;
    r.perFrame = std::move(next.perFrame);
    r.sliceBytes = sliceBytes;
    r.program = std::move(program);
    r.bindings = std::move(bindings);
}

LabFrameState labFrameState(const Scene& scene, const Camera& camera, const Light& light, double aspect) {
    LabFrameState f;
    f.view = cameraView(camera, glm::dvec3(0.0));
    f.projection = cameraProjection(camera, aspect);
    f.eye = camera.position;
    f.light = light;
    f.ambient = scene.ambient;
    return f;
}

void updateLabUniforms(LabRenderer& r, const LabFrameState& frame, uint32_t frameIndex) {
    LabRenderer::FrameUniforms& f = r.perFrame.at(frameIndex);
    for (size_t i = 0; i < r.draws.size(); ++i) {
        LabDrawState draw;
        draw.model = glm::dmat4(1.0);
        draw.model[3] = glm::dvec4(r.draws[i].center, 1.0);
        draw.material = r.draws[i].material;
        auto* slice = static_cast<unsigned char*>(f.block.mapped) + i * r.sliceBytes;
        writeLabUniforms(r.program, r.bindings, frame, draw, {slice, size_t(r.program.blockSize)});
    }
}

void recordLabScene(LabRenderer& r, VkCommandBuffer cmd, const RenderTargets& t, const glm::dvec3& background,
                    uint32_t frameIndex) {
    beginScenePass(cmd, t, background, 1);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.pipeline);
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &r.vertices.buffer, &offset);
    const LabRenderer::FrameUniforms& f = r.perFrame.at(frameIndex);
    for (size_t i = 0; i < r.draws.size(); ++i) {
        const LabRenderer::DrawCall& d = r.draws[i];
        const uint32_t dynamicOffset = uint32_t(i * r.sliceBytes);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.pipelineLayout, 0, 1, &f.set, 1,
                                &dynamicOffset);
        vkCmdSetCullMode(cmd, d.cull);
        vkCmdDraw(cmd, d.vertexCount, 1, d.firstVertex, 0);
    }
    endScenePass(cmd, t);
}

Image renderLabFrame(LabRenderer& r, const LabFrameState& frame, uint32_t width, uint32_t height) {
    if (r.colorFormat != kColorFormat) throw Error("renderLabFrame reads back float color");
    FrameSettings settings;
    settings.width = width;
    settings.height = height;
    updateLabUniforms(r, frame);
    RenderTargets t = createTargets(*r.ctx, settings);
    Image out(width, height);
    try {
        // A student's shader may loop for ever, and nothing stops a running draw: past the limit the frame is
        // given up, and the caller must end the process (the device cannot be waited on or destroyed).
        CommandSlot slot = createCommandSlot(*r.ctx);
        VkResult waited = VK_SUCCESS;
        try {
            beginCommands(slot);
            recordLabScene(r, slot.cmd, t, glm::dvec3(0.0));
            recordReadback(slot.cmd, t, false);
            submitCommands(*r.ctx, slot);
            const double ns = std::clamp(r.frameTimeoutSeconds * 1e9, 0.0, 1.8e19);
            waited = vkWaitForFences(r.ctx->device, 1, &slot.fence, VK_TRUE, uint64_t(ns));
        } catch (...) {
            destroyCommandSlot(*r.ctx, slot);
            throw;
        }
        if (waited == VK_TIMEOUT) {
            char limit[32];
            std::snprintf(limit, sizeof limit, "%g", r.frameTimeoutSeconds);
            throw LabFrameTimeout(r.program.dir + ": a frame took over " + limit +
                                  " s to draw (an endless loop in a shader?)");
        }
        vkCheck(waited, "vkWaitForFences");
        destroyCommandSlot(*r.ctx, slot);
        const float* rgba = static_cast<const float*>(t.readback.mapped);
        for (size_t i = 0; i < size_t(width) * height; ++i)
            for (int k = 0; k < 3; ++k)
                out.rgb[i * 3 + size_t(k)] = rgba[i * 4 + size_t(k)];
    } catch (const LabFrameTimeout&) {
        throw; // the targets are still being drawn into: left as they are
    } catch (...) {
        destroyTargets(*r.ctx, t);
        throw;
    }
    destroyTargets(*r.ctx, t);
    return out;
}

void destroyLabRenderer(LabRenderer& r) {
    if (!r.ctx) return;
    VkDevice device = r.ctx->device;
    vkDeviceWaitIdle(device);
    for (LabRenderer::FrameUniforms& f : r.perFrame)
        destroyBuffer(*r.ctx, f.block);
    destroyBuffer(*r.ctx, r.vertices);
    if (r.pipeline) vkDestroyPipeline(device, r.pipeline, nullptr);
    vkDestroyDescriptorPool(device, r.descriptorPool, nullptr);
    vkDestroyPipelineLayout(device, r.pipelineLayout, nullptr);
    vkDestroyDescriptorSetLayout(device, r.setLayout, nullptr);
    r = LabRenderer{};
}

} // namespace pl
