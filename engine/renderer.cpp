#include "renderer.h"
#include "error.h"
#include "pipelines.h"
#include "vertex_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

namespace pl {
namespace {

gpu::vec4 v4(const glm::dvec3& v, double w = 0.0) {
    return gpu::vec4(float(v.x), float(v.y), float(v.z), float(w));
}

} // namespace

glm::dmat4 cameraView(const Camera& camera, const glm::dvec3& origin) {
    // The inverse of the camera's rigid frame, taken about the origin-relative camera position.
    glm::dmat3 rt = glm::transpose(camera.rotation);
    glm::dmat4 view(rt);
    view[3] = glm::dvec4(-(rt * (camera.position - origin)), 1.0);
    return view;
}

glm::dmat4 cameraProjection(const Camera& camera, double aspect) {
    // Vulkan clip space with y up (the viewport flips it) and reverse-Z: depth 1 at the near plane, 0 at the
    // far plane or at infinity, which spends float depth precision where perspective needs it.
    glm::dmat4 proj(0.0);
    double n = camera.znear, f = camera.zfar;
    if (camera.orthographic) {
        proj[0][0] = 1.0 / camera.xmag;
        proj[1][1] = 1.0 / camera.ymag;
        proj[2][2] = 1.0 / (f - n);
        proj[3][2] = f / (f - n);
        proj[3][3] = 1.0;
    } else {
        double t = std::tan(camera.yfov / 2);
        proj[0][0] = 1.0 / (aspect * t);
        proj[1][1] = 1.0 / t;
        proj[2][3] = -1.0;
        if (std::isinf(f)) {
            proj[3][2] = n;
        } else {
            proj[2][2] = n / (f - n);
            proj[3][2] = n * f / (f - n);
        }
    }
    return proj;
}

glm::dmat4 viewProjection(const Camera& camera, const glm::dvec3& origin, double aspect) {
    return cameraProjection(camera, aspect) * cameraView(camera, origin);
}

void updateMaterials(Renderer& r, const Scene& scene) {
    r.draws.clear();
    for (const Draw& d : scene.draws) {
        const Material& m = scene.materials[d.material];
        gpu::MaterialPush push{};
        push.emissive = v4(m.emissive, m.alphaCutoff);
        push.ambient = v4(m.ambient);
        push.diffuse = v4(m.diffuse, m.alpha);
        push.specular = v4(m.specular, m.shininess);
        push.maps = gpu::vec4(m.occlusionTexture >= 0 ? float(m.occlusionStrength) : 0.0f,
                              float(m.normalScale), m.normalTexture >= 0 ? 1.0f : 0.0f, 0.0f);
        const bool blend = m.alphaMode == AlphaMode::Blend;
        push.flags = gpu::ivec4(
            (m.unlit ? PL_MATERIAL_UNLIT : 0) | (m.doubleSided ? PL_MATERIAL_DOUBLE_SIDED : 0) |
                (m.alphaMode == AlphaMode::Mask ? PL_MATERIAL_MASK : 0) | (blend ? PL_MATERIAL_BLEND : 0),
            int(r.draws.size() * r.lightListStride), m.baseColorTexture, m.emissiveTexture);
        push.draw = gpu::ivec4(int(d.firstIndex / 3), 0, 0, 0);
        r.draws.push_back({d.firstIndex, d.indexCount, push,
                           VkCullModeFlags(m.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT), blend,
                           d.material});
    }
}

// The scene vertex behind the device's vertex n: the same one, or, where the scene is drawn de-indexed, the
// vertex at corner n (device vertex 3t + k is corner k of triangle t).
static uint32_t vertexAt(const Renderer& r, const Scene& scene, size_t n) {
    return r.deindexed ? scene.indices[n] : uint32_t(n);
}

// A vertex normal that vanishes needs its triangle's face normal in the vertex stage (Gouraud), which only
// a vertex of its own triangle can find, by gl_VertexIndex / 3: such scenes are drawn de-indexed. 1e-5, so
// that no normal the shader's float test (< 1e-6) could catch is drawn indexed.
static bool needsDeindexed(const Scene& scene) {
    return std::any_of(scene.normals.begin(), scene.normals.end(),
                       [](const glm::dvec3& n) { return glm::length(n) < 1e-5; });
}

// The vertex streams relative to the origin in float, the index buffer, and the face normals, written
// straight into the mapped buffers: a copy beside them would be the largest allocation of a big scene.
static void uploadGeometry(Renderer& r, const Scene& scene, bool deindexed) {
    Context& ctx = *r.ctx;
    r.deindexed = deindexed || needsDeindexed(scene);
    const size_t count = r.deindexed ? scene.indices.size() : scene.positions.size();
    r.vertices = createHostBuffer(ctx, std::max<VkDeviceSize>(sizeof(Vertex) * count, sizeof(Vertex)),
                                  VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    auto* vertices = static_cast<Vertex*>(r.vertices.mapped);
    for (size_t i = 0; i < count; ++i) {
        const uint32_t v = vertexAt(r, scene, i);
        const glm::dvec3 p = scene.positions[v] - r.origin, &n = scene.normals[v];
        vertices[i] = {{float(p.x), float(p.y), float(p.z)}, {float(n.x), float(n.y), float(n.z)}};
    }
    r.perVertexColor = !scene.colors.empty();
    const size_t colorCount = r.perVertexColor ? count : 1;
    r.colors = createHostBuffer(ctx, sizeof(ColorVertex) * colorCount, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    auto* colors = static_cast<ColorVertex*>(r.colors.mapped);
    for (size_t i = 0; i < colorCount; ++i) {
        const glm::dvec3 c = r.perVertexColor ? scene.colors[vertexAt(r, scene, i)] : glm::dvec3(1.0);
        colors[i] = {{float(c.x), float(c.y), float(c.z)}};
    }
    r.perVertexSurface = !scene.texCoords.empty();
    const size_t surfaceCount = r.perVertexSurface ? count : 1;
    r.surface =
        createHostBuffer(ctx, sizeof(SurfaceVertex) * surfaceCount, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    auto* surface = static_cast<SurfaceVertex*>(r.surface.mapped);
    surface[0] = SurfaceVertex{};
    for (size_t i = 0; r.perVertexSurface && i < count; ++i) {
        const uint32_t v = vertexAt(r, scene, i);
        const glm::dvec2 uv = scene.texCoords[v];
        const glm::dvec4 t = scene.tangents.empty() ? glm::dvec4(0.0) : scene.tangents[v];
        surface[i] = {{float(uv.x), float(uv.y)}, {float(t.x), float(t.y), float(t.z), float(t.w)}};
    }
    if (!r.deindexed) {
        r.indices = createHostBuffer(ctx, std::max<VkDeviceSize>(4 * scene.indices.size(), 4),
                                     VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
        if (!scene.indices.empty())
            std::memcpy(r.indices.mapped, scene.indices.data(), 4 * scene.indices.size());
    }
    const size_t triangles = scene.faceNormals.size();
    r.faceNormals =
        createHostBuffer(ctx, std::max<VkDeviceSize>(12 * triangles, 12), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    auto* faces = static_cast<float*>(r.faceNormals.mapped);
    for (size_t t = 0; t < triangles; ++t)
        for (int k = 0; k < 3; ++k)
            faces[3 * t + size_t(k)] = float(scene.faceNormals[t][k]);
}

// Opaque and masked draws in scene order, then blended ones from the farthest to the nearest center, so that
// each is blended over what lies behind it (per draw, not per triangle: docs/scenes.md).
static void orderDraws(Renderer& r, const glm::dvec3& eye) {
    std::vector<uint32_t> opaque, blended;
    for (uint32_t i = 0; i < r.draws.size(); ++i)
        (r.draws[i].blend ? blended : opaque).push_back(i);
    auto distance = [&](uint32_t i) { return glm::length(r.bounds.at(i).center - eye); };
    std::stable_sort(blended.begin(), blended.end(),
                     [&](uint32_t a, uint32_t b) { return distance(a) > distance(b); });
    opaque.insert(opaque.end(), blended.begin(), blended.end());
    r.drawOrder = std::move(opaque);
}

// Set 1 of each material: its base color and emissive textures, white where it has none.
static void createMaterialSets(Renderer& r, const Scene& scene) {
    for (const Material& m : scene.materials) {
        VkDescriptorSet set = allocateSet(r, r.materialSetLayout);
        writeImageBinding(r, set, PL_BINDING_BASE_COLOR_TEXTURE,
                          textureDescriptor(r.textures, m.baseColorTexture));
        writeImageBinding(r, set, PL_BINDING_EMISSIVE_TEXTURE,
                          textureDescriptor(r.textures, m.emissiveTexture));
        writeImageBinding(r, set, PL_BINDING_OCCLUSION_TEXTURE,
                          textureDescriptor(r.textures, m.occlusionTexture));
        writeImageBinding(r, set, PL_BINDING_NORMAL_TEXTURE, textureDescriptor(r.textures, m.normalTexture));
        r.materialSets.push_back(set);
    }
}

void createRenderer(Renderer& r, Context& ctx, const Scene& scene, const RendererOptions& options) {
    r.ctx = &ctx;
    r.origin = scene.camera.position;

    uploadGeometry(r, scene, options.deindexed);
    r.bounds = drawBounds(scene);
    r.geometryEffects = geometryEffects(scene);
    r.lightLists = options.lightLists;
    r.everyEffect = options.everyEffect;
    r.noperspectiveBySmooth = noperspectiveBySmooth(ctx, options.noperspective);
    r.lightListStride = uint32_t(scene.lights.size()) + 1;
    updateMaterials(r, scene);

    r.textures = uploadTextures(ctx, scene);
    r.library = options.library;
    if (r.library) {
        r.setLayout = r.library->setLayout;
        r.materialSetLayout = r.library->materialSetLayout;
        r.pipelineLayout = r.library->pipelineLayout;
        r.pipelineCache = r.library->pipelineCache;
    } else {
        createLayouts(r);
    }
    const uint32_t frames = std::max(1u, options.framesInFlight);
    createDescriptorPool(r, frames, uint32_t(scene.materials.size()));
    createMaterialSets(r, scene);
    const VkDeviceSize listBytes = VkDeviceSize(r.lightListStride) * std::max<size_t>(1, r.draws.size()) * 4;
    r.perFrame.resize(frames);
    for (Renderer::FrameUniforms& f : r.perFrame) {
        f.frame = createHostBuffer(ctx, sizeof(gpu::FrameData), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
        f.lights =
            createHostBuffer(ctx, sizeof(gpu::LightData) * PL_MAX_LIGHTS, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
        std::memset(f.lights.mapped, 0, sizeof(gpu::LightData) * PL_MAX_LIGHTS);
        f.lightLists = createHostBuffer(ctx, listBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        std::memset(f.lightLists.mapped, 0, listBytes);
        f.diagnostics =
            createHostBuffer(ctx, sizeof(gpu::DiagnosticsData), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        std::memset(f.diagnostics.mapped, 0, sizeof(gpu::DiagnosticsData));
        f.set = allocateSet(r, r.setLayout);
        writeBufferBinding(r, f.set, PL_BINDING_FRAME, f.frame, sizeof(gpu::FrameData));
        writeBufferBinding(r, f.set, PL_BINDING_LIGHTS, f.lights, sizeof(gpu::LightData) * PL_MAX_LIGHTS);
        writeBufferBinding(r, f.set, PL_BINDING_LIGHT_LISTS, f.lightLists, listBytes);
        writeBufferBinding(r, f.set, PL_BINDING_DIAGNOSTICS, f.diagnostics, sizeof(gpu::DiagnosticsData));
        writeBufferBinding(r, f.set, PL_BINDING_FACE_NORMALS, r.faceNormals, r.faceNormals.size);
    }
    if (!r.library) openPipelineCache(r, options.pipelineCachePath);
}

void destroyRenderer(Renderer& r) {
    if (!r.ctx) return;
    Context& ctx = *r.ctx;
    vkDeviceWaitIdle(ctx.device);
    if (r.descriptorPool) vkDestroyDescriptorPool(ctx.device, r.descriptorPool, nullptr);
    if (!r.library) { // the borrowed ones belong to the library
        savePipelineCache(r);
        for (auto& [key, p] : r.pipelines)
            vkDestroyPipeline(ctx.device, p, nullptr);
        r.pipelines.clear();
        if (r.pipelineCache) vkDestroyPipelineCache(ctx.device, r.pipelineCache, nullptr);
        if (r.pipelineLayout) vkDestroyPipelineLayout(ctx.device, r.pipelineLayout, nullptr);
        if (r.setLayout) vkDestroyDescriptorSetLayout(ctx.device, r.setLayout, nullptr);
        if (r.materialSetLayout) vkDestroyDescriptorSetLayout(ctx.device, r.materialSetLayout, nullptr);
    }
    destroyBuffer(ctx, r.vertices);
    destroyBuffer(ctx, r.surface);
    destroyBuffer(ctx, r.colors);
    destroyBuffer(ctx, r.indices);
    destroyBuffer(ctx, r.faceNormals);
    for (Renderer::FrameUniforms& f : r.perFrame) {
        destroyBuffer(ctx, f.frame);
        destroyBuffer(ctx, f.lights);
        destroyBuffer(ctx, f.lightLists);
        destroyBuffer(ctx, f.diagnostics);
    }
    destroyTextures(ctx, r.textures);
    r = Renderer{};
}

void updateUniforms(Renderer& r, const Scene& scene, const Effects& effects, const Camera& camera,
                    const FrameSettings& settings, uint32_t frameIndex) {
    Renderer::FrameUniforms& target = r.perFrame.at(frameIndex);
    gpu::FrameData frame{};
    frame.viewProj =
        gpu::mat4(viewProjection(camera, r.origin, double(settings.width) / double(settings.height)));
    frame.camera = v4(camera.position - r.origin, settings.display ? settings.displayScale : 1.0);
    frame.ambient = v4(scene.ambient);
    frame.options =
        gpu::ivec4(int(scene.lights.size()),
                   settings.variant.specular == Specular::Phong ? PL_SPECULAR_PHONG : PL_SPECULAR_BLINN,
                   int(switchesFor(effects, settings)), 0);
    std::memcpy(target.frame.mapped, &frame, sizeof frame);
    std::memset(target.diagnostics.mapped, 0, sizeof(gpu::DiagnosticsData)); // counted afresh each frame
    orderDraws(r, camera.position);
    auto* lights = static_cast<gpu::LightData*>(target.lights.mapped);
    for (size_t i = 0; i < scene.lights.size() && i < PL_MAX_LIGHTS; ++i) {
        const Light& l = scene.lights[i];
        int type = l.type == LightType::Spot          ? PL_LIGHT_SPOT
                   : l.type == LightType::Directional ? PL_LIGHT_DIRECTIONAL
                                                      : PL_LIGHT_POINT;
        lights[i].position = v4(l.position - r.origin, type);
        lights[i].direction = v4(l.direction, l.range);
        lights[i].intensity = v4(l.intensity, std::cos(l.outerCone));
        // Per light, in double, once: the spot's falloff scale (a narrow cone's cosines differ in their last
        // float digits) instead of a subtraction and a division per fragment.
        double coneWidth = std::max(std::cos(l.innerCone) - std::cos(l.outerCone), 1e-4);
        lights[i].attenuation = v4(l.attenuation, 1.0 / coneWidth);
    }
    // Light lists, again each frame: lights move in the viewer.
    auto* lists = static_cast<uint32_t*>(target.lightLists.mapped);
    for (size_t d = 0; d < r.bounds.size(); ++d) {
        uint32_t* list = lists + d * r.lightListStride;
        uint32_t count = 0;
        for (uint32_t i = 0; i < scene.lights.size() && i < PL_MAX_LIGHTS; ++i)
            if (!r.lightLists || lightCanReach(scene.lights[i], r.bounds[d])) list[1 + count++] = i;
        list[0] = count;
    }
}

namespace {

std::string gib(VkDeviceSize bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f GiB", double(bytes) / double(1ull << 30));
    return text;
}

// Refuses, in one line and before anything is made, a frame the device cannot hold: larger than its image
// limit, an attachment larger than its largest allocation, or all of them past its device-local memory.
void checkTargetsFit(Context& ctx, const FrameSettings& settings, const RenderTargets& t,
                     VkFormat colorFormat) {
    const uint32_t width = settings.width, height = settings.height;
    const std::string size = "--size " + std::to_string(width) + "x" + std::to_string(height);
    const std::string device = ctx.properties.deviceName;
    const uint32_t maxSide = ctx.properties.limits.maxImageDimension2D;
    if (width > maxSide || height > maxSide)
        throw Error(size + ": " + device + " draws images of at most " + std::to_string(maxSide) +
                    " pixels a side");
    struct Attachment {
        const char* name;
        VkFormat format;
        VkSampleCountFlagBits samples;
        VkImageUsageFlags usage;
    };
    const VkImageUsageFlags color = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    std::vector<Attachment> attachments = {
        {"color", colorFormat, VK_SAMPLE_COUNT_1_BIT, color},
        {"depth", kDepthFormat, t.samples, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT}};
    if (!t.display) attachments.push_back({"triangle-id", kIdFormat, VK_SAMPLE_COUNT_1_BIT, color});
    if (t.samples != VK_SAMPLE_COUNT_1_BIT) {
        attachments.push_back(
            {"multisampled color", colorFormat, t.samples, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
        if (!t.display)
            attachments.push_back(
                {"multisampled id", kIdFormat, t.samples, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
    }
    VkDeviceSize total = VkDeviceSize(width) * height * (t.display ? 4 : 16 + 4); // the readback buffer
    for (const Attachment& a : attachments) {
        VkImageFormatProperties limits{};
        if (vkGetPhysicalDeviceImageFormatProperties(ctx.physicalDevice, a.format, VK_IMAGE_TYPE_2D,
                                                     VK_IMAGE_TILING_OPTIMAL, a.usage, 0,
                                                     &limits) != VK_SUCCESS)
            throw Error(device + " has no " + a.name + " target of the format phonglab draws");
        VkDeviceSize bytes = textureBytes(ctx, width, height, a.format, a.usage, a.samples);
        if (width > limits.maxExtent.width || height > limits.maxExtent.height ||
            bytes > limits.maxResourceSize)
            throw Error(size + ": the " + a.name + " target needs " + std::to_string(bytes) + " bytes; " +
                        device + " allows one image at most " + std::to_string(limits.maxResourceSize));
        if (ctx.maxAllocationSize && bytes > ctx.maxAllocationSize)
            throw Error(size + ": the " + a.name + " target needs " + std::to_string(bytes) + " bytes; " +
                        device + " allocates at most " + std::to_string(ctx.maxAllocationSize) + " at once");
        total += bytes;
    }
    VkDeviceSize heap = 0;
    for (uint32_t i = 0; i < ctx.memory.memoryHeapCount; ++i)
        if (ctx.memory.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            heap = std::max(heap, ctx.memory.memoryHeaps[i].size);
    if (heap && total > heap)
        throw Error(size + ": the frame's targets need " + gib(total) + ", more than the " + gib(heap) +
                    " of memory of " + device);
}

void makeTargets(Context& ctx, const FrameSettings& settings, VkFormat colorFormat, RenderTargets& t) {
    const uint32_t width = settings.width, height = settings.height;
    const bool msaa = t.samples != VK_SAMPLE_COUNT_1_BIT;
    VkImageUsageFlags colorUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    t.color = createTexture(ctx, width, height, colorFormat, colorUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    if (!t.display)
        t.ids = createTexture(ctx, width, height, kIdFormat, colorUsage, VK_IMAGE_ASPECT_COLOR_BIT);
    if (msaa) {
        t.colorMS = createTexture(ctx, width, height, colorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, t.samples);
        if (!t.display)
            t.idsMS = createTexture(ctx, width, height, kIdFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                    VK_IMAGE_ASPECT_COLOR_BIT, t.samples);
    }
    t.depth = createTexture(ctx, width, height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                            VK_IMAGE_ASPECT_DEPTH_BIT, t.samples);
    t.readback = createHostBuffer(ctx, VkDeviceSize(width) * height * (t.display ? 4 : 16 + 4),
                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT);
}

} // namespace

RenderTargets createTargets(Context& ctx, const FrameSettings& settings) {
    RenderTargets t;
    t.samples = settings.msaa >= 4 ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT;
    t.display = settings.display;
    const VkFormat colorFormat = t.display ? kDisplayFormat : kColorFormat;
    checkTargetsFit(ctx, settings, t, colorFormat);
    try {
        makeTargets(ctx, settings, colorFormat, t);
    } catch (...) {
        destroyTargets(ctx, t);
        throw;
    }
    return t;
}

void destroyTargets(Context& ctx, RenderTargets& t) {
    destroyTexture(ctx, t.color);
    destroyTexture(ctx, t.ids);
    destroyTexture(ctx, t.colorMS);
    destroyTexture(ctx, t.idsMS);
    destroyTexture(ctx, t.depth);
    destroyBuffer(ctx, t.readback);
}

void beginScenePass(VkCommandBuffer cmd, const RenderTargets& t, const glm::dvec3& background,
                    uint32_t colorAttachments) {
    const VkPipelineStageFlags2 colorStage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    const VkPipelineStageFlags2 depthStages =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    // Previous contents are cleared, so UNDEFINED is the honest old layout; the wait covers an earlier
    // frame's copy.
    const bool msaa = t.samples != VK_SAMPLE_COUNT_1_BIT;
    for (VkImage image : {t.color.image, t.ids.image, t.colorMS.image, t.idsMS.image})
        if (image)
            imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0,
                         colorStage, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    imageBarrier(cmd, t.depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                 VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, depthStages,
                 VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, depthStages,
                 VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT);

    VkRenderingAttachmentInfo colors[2] = {};
    for (int i = 0; i < 2; ++i) {
        colors[i].sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO;
        const Texture& single = i == 0 ? t.color : t.ids;
        colors[i].imageView = msaa ? (i == 0 ? t.colorMS.view : t.idsMS.view) : single.view;
        colors[i].imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        colors[i].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        colors[i].storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
        if (msaa) { // colors average over the samples; an id cannot, so it takes sample 0
            colors[i].resolveMode = i == 0 ? VK_RESOLVE_MODE_AVERAGE_BIT : VK_RESOLVE_MODE_SAMPLE_ZERO_BIT;
            colors[i].resolveImageView = single.view;
            colors[i].resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        }
    }
    const glm::dvec3& bg = background;
    colors[0].clearValue.color = {{float(bg.x), float(bg.y), float(bg.z), 1.0f}};
    colors[1].clearValue.color.uint32[0] = kBackgroundId;
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth.imageView = t.depth.view;
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.clearValue.depthStencil = {0.0f, 0}; // reverse-Z: 0 is the far plane
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {t.color.width, t.color.height}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = colorAttachments;
    rendering.pColorAttachments = colors;
    rendering.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &rendering);

    // A negative height puts +y up, as in the lab's OpenGL, and keeps counter-clockwise as the front face.
    VkViewport viewport{0.0f, float(t.color.height), float(t.color.width), -float(t.color.height), 0.0f,
                        1.0f};
    VkRect2D scissor{{0, 0}, {t.color.width, t.color.height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
}

void recordScene(Renderer& r, VkCommandBuffer cmd, const RenderTargets& t, const FrameSettings& settings,
                 VkPipeline pipeline, uint32_t frameIndex) {
    beginScenePass(cmd, t, settings.background, t.display ? 1 : 2);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.pipelineLayout, 0, 1,
                            &r.perFrame.at(frameIndex).set, 0, nullptr);
    const VkBuffer buffers[3] = {r.vertices.buffer, r.surface.buffer, r.colors.buffer};
    const VkDeviceSize offsets[3] = {0, 0, 0};
    const VkDeviceSize strides[3] = {sizeof(Vertex), r.perVertexSurface ? sizeof(SurfaceVertex) : 0,
                                     r.perVertexColor ? sizeof(ColorVertex) : 0};
    vkCmdBindVertexBuffers2(cmd, 0, 3, buffers, offsets, nullptr, strides);
    if (!r.deindexed) vkCmdBindIndexBuffer(cmd, r.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    if (r.drawOrder.size() != r.draws.size()) orderDraws(r, r.origin);
    uint32_t boundMaterial = UINT32_MAX;
    for (uint32_t index : r.drawOrder) {
        const Renderer::DrawCall& d = r.draws[index];
        if (d.blend) {
            const auto& twins = r.library ? r.library->blendTwin : r.blendTwin;
            auto twin = twins.find(pipeline);
            if (twin != twins.end() && twin->second != pipeline) {
                pipeline = twin->second; // the blended draws come last: switched once
                vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
            }
        }
        if (d.materialIndex != boundMaterial) {
            vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.pipelineLayout, 1, 1,
                                    &r.materialSets.at(d.materialIndex), 0, nullptr);
            boundMaterial = d.materialIndex;
        }
        vkCmdSetCullMode(cmd, d.cull);
        vkCmdPushConstants(cmd, r.pipelineLayout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                           0, sizeof d.material, &d.material);
        if (r.deindexed)
            vkCmdDraw(cmd, d.indexCount, 1, d.firstIndex, 0); // firstIndex keeps gl_VertexIndex / 3 global
        else
            vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, 0, 0);
    }
    endScenePass(cmd, t);
    // The fragment stage's count of non-finite colors, for the host to read once the frame's fence signals.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

void endScenePass(VkCommandBuffer cmd, const RenderTargets& t) {
    vkCmdEndRendering(cmd);
    for (VkImage image : {t.onSwapchain ? VK_NULL_HANDLE : t.color.image, t.ids.image})
        if (image)
            imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                         VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                         VK_ACCESS_2_TRANSFER_READ_BIT);
}

void recordReadback(VkCommandBuffer cmd, const RenderTargets& t, bool ids) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {t.color.width, t.color.height, 1};
    vkCmdCopyImageToBuffer(cmd, t.color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1,
                           &region);
    if (ids && t.ids.image) {
        region.bufferOffset = VkDeviceSize(t.color.width) * t.color.height * 16;
        vkCmdCopyImageToBuffer(cmd, t.ids.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1,
                               &region);
    }
    // Make the transfer writes visible to the host before the fence lets us read the mapped buffer.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

GpuFrame renderFrame(Renderer& r, const Scene& scene, const FrameSettings& settings) {
    Context& ctx = *r.ctx;
    const uint32_t W = settings.width, H = settings.height;
    Effects effects = effectsOf(r, scene);
    VkPipeline pipeline = pipelineFor(r, pipelineKey(settings, effects, settings.variant.interp));
    updateUniforms(r, scene, effects, scene.camera, settings);
    if (settings.display)
        throw Error("renderFrame reads back float color and ids: it needs analysis targets");
    RenderTargets t = createTargets(ctx, settings);
    try {
        submitOnce(ctx, [&](VkCommandBuffer cmd) {
            recordScene(r, cmd, t, settings, pipeline);
            recordReadback(cmd, t, true);
        });
    } catch (...) {
        destroyTargets(ctx, t);
        throw;
    }
    GpuFrame frame;
    frame.color = Image(W, H);
    frame.ids.resize(size_t(W) * H);
    const float* rgba = static_cast<const float*>(t.readback.mapped);
    for (size_t i = 0; i < size_t(W) * H; ++i)
        for (int k = 0; k < 3; ++k)
            frame.color.rgb[i * 3 + size_t(k)] = rgba[i * 4 + size_t(k)];
    std::memcpy(frame.ids.data(), static_cast<const char*>(t.readback.mapped) + size_t(W) * H * 16,
                size_t(W) * H * 4);
    destroyTargets(ctx, t);
    return frame;
}

uint32_t nonFiniteFragments(const Renderer& r, uint32_t frameIndex) {
    return uint32_t(
        static_cast<const gpu::DiagnosticsData*>(r.perFrame.at(frameIndex).diagnostics.mapped)->counts.x);
}

} // namespace pl
