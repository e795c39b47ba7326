#include "render/renderer.h"
#include "core/error.h"
#include "core/parallel.h"
#include "render/material_textures.h"
#include "render/pipelines.h"
#include "render/vertex_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <numeric>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace pl {
namespace {

gpu::vec4 v4(const glm::dvec3& v, double w = 0.0) {
    return gpu::vec4(float(v.x), float(v.y), float(v.z), float(w));
}

} // namespace

void updateMaterials(Renderer& r, const Scene& scene) {
    r.draws.clear();
    for (const Draw& d : scene.draws) {
        const Material& m = scene.materials[d.material];
        gpu::MaterialPush push{};
        push.emissive = v4(m.emissive);
        push.ambient = v4(m.ambient);
        push.diffuse = v4(m.diffuse);
        push.specular = v4(m.specular);
        PL_MATERIAL_ALPHA_CUTOFF(push) = float(m.alphaCutoff);
        PL_MATERIAL_ALPHA(push) = float(m.alpha);
        PL_MATERIAL_SHININESS(push) = float(m.shininess);
        PL_MATERIAL_OCCLUSION_STRENGTH(push) = float(m.occlusionStrength);
        PL_MATERIAL_NORMAL_SCALE(push) = float(m.normalScale);
        for (const MaterialTexture& t : kMaterialTextures)
            if (m.*t.index >= 0) PL_MATERIAL_MAPS(push) |= 1 << t.binding;
        const bool blend = m.alphaMode == AlphaMode::Blend;
        PL_MATERIAL_FLAGS(push) =
            (m.unlit ? PL_MATERIAL_UNLIT : 0) | (m.doubleSided ? PL_MATERIAL_DOUBLE_SIDED : 0) |
            (m.alphaMode == AlphaMode::Mask ? PL_MATERIAL_MASK : 0) | (blend ? PL_MATERIAL_BLEND : 0);
        PL_MATERIAL_LIGHT_LIST(push) = int(r.draws.size() * r.lightListStride);
        PL_MATERIAL_REORDERED(push) = r.reordered ? 1 : 0; // the first triangle is set per recorded draw
        r.draws.push_back({r.deviceFirstIndex.at(r.draws.size()), d.indexCount, push,
                           VkCullModeFlags(m.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT), blend,
                           d.material});
    }
}

// Blended draws are blended from the farthest bounds center to the nearest (orderDraws).
static double blendDistance(const Bounds& b, const glm::dvec3& eye) {
    return glm::length(b.center() - eye);
}

// The scene's draws in the order their triangles take on the device (Renderer::deviceFirstIndex): the
// opaque ones grouped by material, in the scene's order within each, then the blended ones grouped by
// material, within each in the order the scene's camera blends them (orderDraws), so that a frame from near
// it finds a material's blended draws next to each other on the device where their footprints let them merge.
// Unmerged, the scene's order.
static std::vector<uint32_t> deviceDrawOrder(const Scene& scene, const std::vector<Bounds>& bounds,
                                             bool merge) {
    std::vector<uint32_t> order(scene.draws.size());
    std::iota(order.begin(), order.end(), 0u);
    if (!merge) return order;
    auto blended = [&](uint32_t d) {
        return scene.materials.at(scene.draws[d].material).alphaMode == AlphaMode::Blend;
    };
    auto distance = [&](uint32_t d) { return blendDistance(bounds.at(d), scene.camera.position); };
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        const bool blendA = blended(a), blendB = blended(b);
        if (blendA != blendB) return blendB;
        if (scene.draws[a].material != scene.draws[b].material)
            return scene.draws[a].material < scene.draws[b].material;
        return blendA && distance(a) > distance(b);
    });
    return order;
}

// The device's corners, the draws' in deviceDrawOrder. Walked in order where they are not the scene's own;
// only a scene drawn de-indexed keeps a table of them, as its vertex streams are written corner by corner.
struct DeviceCorners {
    size_t count = 0;
    std::vector<uint32_t> order;       // the scene's draws in the device's order
    std::vector<uint32_t> sceneCorner; // de-indexed and reordered: the scene corner behind each device corner
    uint32_t at(size_t n) const { return sceneCorner.empty() ? uint32_t(n) : sceneCorner[n]; }
    // f(device corner, scene corner) for every corner, in the device's order.
    template <class F> void forEach(const Scene& scene, F f) const {
        size_t n = 0;
        for (uint32_t d : order)
            for (uint32_t k = 0; k < scene.draws[d].indexCount; ++k)
                f(n++, scene.draws[d].firstIndex + k);
    }
};

static DeviceCorners layOutCorners(Renderer& r, const Scene& scene, bool merge) {
    DeviceCorners corners;
    corners.order = deviceDrawOrder(scene, r.bounds, merge);
    r.deviceFirstIndex.assign(scene.draws.size(), 0);
    uint64_t next = 0;
    bool moved = false;
    for (uint32_t d : corners.order) {
        r.deviceFirstIndex[d] = uint32_t(next);
        moved = moved || next != scene.draws[d].firstIndex;
        next += scene.draws[d].indexCount;
        if (next > UINT32_MAX) throw Error(scene.path + ": the draws name more than 2^32 corners");
    }
    corners.count = size_t(next);
    r.reordered = moved || next != scene.indices.size();
    if (r.reordered && r.deindexed) {
        corners.sceneCorner.resize(corners.count);
        corners.forEach(scene, [&](size_t n, uint32_t corner) { corners.sceneCorner[n] = corner; });
    }
    return corners;
}

// The scene vertex behind the device's vertex n: the same one, or, where the scene is drawn de-indexed, the
// vertex at device corner n (device vertex 3t + k is corner k of the device's triangle t).
static uint32_t vertexAt(const Renderer& r, const Scene& scene, const DeviceCorners& corners, size_t n) {
    return r.deindexed ? scene.indices[corners.at(n)] : uint32_t(n);
}

// A vertex normal that vanishes needs its triangle's face normal in the vertex stage (Gouraud), which only
// a vertex of its own triangle can find, by gl_VertexIndex / 3: such scenes are drawn de-indexed. 1e-5, so
// that no normal the shader's float test (< 1e-6) could catch is drawn indexed.
static bool needsDeindexed(const Scene& scene) {
    return std::any_of(scene.normals.begin(), scene.normals.end(),
                       [](const glm::dvec3& n) { return glm::length(n) < 1e-5; });
}

// The vertex streams less the world offset in float, the index buffer, and the face normals, written
// straight into the mapped buffers: a copy beside them would be the largest allocation of a big scene.
static void uploadGeometry(Renderer& r, const Scene& scene, bool deindexed, bool merge) {
    Context& ctx = *r.ctx;
    r.deindexed = deindexed || needsDeindexed(scene);
    const DeviceCorners corners = layOutCorners(r, scene, merge);
    const size_t count = r.deindexed ? corners.count : scene.positions.size();
    r.vertices = createHostBuffer(ctx, std::max<VkDeviceSize>(sizeof(Vertex) * count, sizeof(Vertex)),
                                  VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    auto* vertices = static_cast<Vertex*>(r.vertices.mapped);
    for (size_t i = 0; i < count; ++i) {
        const uint32_t v = vertexAt(r, scene, corners, i);
        const glm::dvec3 p = scene.positions[v] - r.worldOffset, &n = scene.normals[v];
        vertices[i] = {{float(p.x), float(p.y), float(p.z)}, {float(n.x), float(n.y), float(n.z)}};
    }
    r.perVertexColor = !scene.colors.empty();
    const size_t colorCount = r.perVertexColor ? count : 1;
    r.colors = createHostBuffer(ctx, sizeof(ColorVertex) * colorCount, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    auto* colors = static_cast<ColorVertex*>(r.colors.mapped);
    for (size_t i = 0; i < colorCount; ++i) {
        const glm::dvec3 c =
            r.perVertexColor ? scene.colors[vertexAt(r, scene, corners, i)] : glm::dvec3(1.0);
        colors[i] = {{float(c.x), float(c.y), float(c.z)}};
    }
    r.perVertexSurface = !scene.texCoords.empty();
    const size_t surfaceCount = r.perVertexSurface ? count : 1;
    r.surface =
        createHostBuffer(ctx, sizeof(SurfaceVertex) * surfaceCount, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    auto* surface = static_cast<SurfaceVertex*>(r.surface.mapped);
    surface[0] = SurfaceVertex{};
    for (size_t i = 0; r.perVertexSurface && i < count; ++i) {
        const uint32_t v = vertexAt(r, scene, corners, i);
        const glm::dvec2 uv = scene.texCoords[v];
        const glm::dvec4 t = scene.tangents.empty() ? glm::dvec4(0.0) : scene.tangents[v];
        surface[i] = {{float(uv.x), float(uv.y)}, {float(t.x), float(t.y), float(t.z), float(t.w)}};
    }
    if (!r.deindexed) {
        r.indices = createHostBuffer(ctx, std::max<VkDeviceSize>(4 * corners.count, 4),
                                     VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
        auto* indices = static_cast<uint32_t*>(r.indices.mapped);
        if (!r.reordered && corners.count > 0) std::memcpy(indices, scene.indices.data(), 4 * corners.count);
        if (r.reordered)
            corners.forEach(scene, [&](size_t n, uint32_t corner) { indices[n] = scene.indices[corner]; });
    }
    const size_t deviceTriangles = r.reordered ? corners.count / 3 : 1;
    r.sceneTriangles =
        createHostBuffer(ctx, 4 * std::max<size_t>(deviceTriangles, 1), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    auto* sceneTriangles = static_cast<uint32_t*>(r.sceneTriangles.mapped);
    sceneTriangles[0] = 0;
    if (r.reordered)
        corners.forEach(scene, [&](size_t n, uint32_t corner) {
            if (n % 3 == 0 && n / 3 < deviceTriangles) sceneTriangles[n / 3] = corner / 3;
        });
    const size_t triangles = scene.faceNormals.size();
    r.faceNormals =
        createHostBuffer(ctx, std::max<VkDeviceSize>(12 * triangles, 12), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    auto* faces = static_cast<float*>(r.faceNormals.mapped);
    for (size_t t = 0; t < triangles; ++t)
        for (int k = 0; k < 3; ++k)
            faces[3 * t + size_t(k)] = float(scene.faceNormals[t][k]);
}

static bool overlap(const Renderer::Footprint& a, const Renderer::Footprint& b) {
    return !(a.x1 < b.x0 || b.x1 < a.x0 || a.y1 < b.y0 || b.y1 < a.y0); // NaN overlaps
}

// Runs of draws that one call records (Renderer::recorded): next to each other on the device, with the same
// material and the same light list this frame (lights move in the viewer). Opaque and masked draws merge
// where they are next to each other in the frame's order too. A blended draw joins an earlier run of its
// material where it overlaps on screen none of the runs recorded after that one, nor the run itself where it
// goes in front of it on the device: every pixel then sees its blended draws in the frame's order.
static void planRecordedDraws(Renderer& r, const uint32_t* lists) {
    auto sameRun = [&](const Renderer::RecordedDraw& run, uint32_t draw) {
        const uint32_t *la = lists + size_t(run.draw) * r.lightListStride,
                       *lb = lists + size_t(draw) * r.lightListStride;
        return r.draws[run.draw].materialIndex == r.draws[draw].materialIndex && la[0] == lb[0] &&
               std::equal(la + 1, la + 1 + la[0], lb + 1);
    };
    const bool placed = r.footprints.size() == r.draws.size();
    r.recorded.clear();
    std::vector<Renderer::Footprint> covered; // per blended run, where its draws touch the target
    size_t blendedFrom = 0;                   // the first blended run
    for (uint32_t index : r.drawOrder) {
        const Renderer::DrawCall& d = r.draws[index];
        if (!d.blend && r.mergeDraws && !r.recorded.empty()) {
            Renderer::RecordedDraw& run = r.recorded.back();
            if (run.firstIndex + run.indexCount == d.firstIndex && sameRun(run, index)) {
                run.indexCount += d.indexCount;
                continue;
            }
        }
        if (!d.blend) blendedFrom = r.recorded.size() + 1;
        // Where the frame was not placed (no footprints), a blended draw is taken to cover every pixel.
        const Renderer::Footprint here =
            placed ? r.footprints[index] : Renderer::Footprint{-INFINITY, -INFINITY, INFINITY, INFINITY};
        bool merged = false;
        for (size_t k = r.recorded.size(); d.blend && r.mergeDraws && k-- > blendedFrom;) {
            Renderer::RecordedDraw& run = r.recorded[k];
            Renderer::Footprint& runCovers = covered[k - blendedFrom];
            if (sameRun(run, index) && run.firstIndex + run.indexCount == d.firstIndex) {
                run.indexCount += d.indexCount; // drawn after the run, as in the frame's order
                merged = true;
            } else if (sameRun(run, index) && d.firstIndex + d.indexCount == run.firstIndex &&
                       !overlap(here, runCovers)) {
                run.firstIndex = d.firstIndex; // drawn before the run, which it does not overlap
                run.indexCount += d.indexCount;
                merged = true;
            } else if (overlap(here, runCovers)) {
                break; // it must stay behind this run
            }
            if (merged)
                runCovers = {std::min(runCovers.x0, here.x0), std::min(runCovers.y0, here.y0),
                             std::max(runCovers.x1, here.x1), std::max(runCovers.y1, here.y1)};
        }
        if (merged) continue;
        r.recorded.push_back({d.firstIndex, d.indexCount, index});
        if (d.blend) covered.push_back(here);
    }
}

// Each blended draw's footprint this frame: its box's corners projected, a pixel wider on each side for the
// rasterizer's rounding; the whole plane where a corner lies behind the eye, so the box may wrap around it.
static void placeBlendedDraws(Renderer& r, const glm::dmat4& viewProj, const FrameSettings& settings) {
    r.footprints.assign(r.draws.size(), Renderer::Footprint{});
    for (size_t i = 0; i < r.draws.size(); ++i) {
        const Bounds& b = r.bounds.at(i);
        if (!r.draws[i].blend || !(b.lo.x <= b.hi.x)) continue; // a draw of no triangles touches nothing
        Renderer::Footprint& f = r.footprints[i];
        for (int c = 0; c < 8; ++c) {
            const glm::dvec3 corner((c & 1 ? b.hi : b.lo).x, (c & 2 ? b.hi : b.lo).y,
                                    (c & 4 ? b.hi : b.lo).z);
            const glm::dvec4 clip = viewProj * glm::dvec4(corner - r.worldOffset, 1.0);
            if (!(clip.w > 1e-9)) {
                f = {-INFINITY, -INFINITY, INFINITY, INFINITY};
                break;
            }
            const double x = (clip.x / clip.w * 0.5 + 0.5) * settings.width,
                         y = (clip.y / clip.w * 0.5 + 0.5) * settings.height;
            f = {std::min(f.x0, x - 1), std::min(f.y0, y - 1), std::max(f.x1, x + 1), std::max(f.y1, y + 1)};
        }
    }
}

// Opaque and masked draws in the device's order, then blended ones from the farthest to the nearest center,
// so that each is blended over what lies behind it (per draw, not per triangle: docs/scenes.md).
static void orderDraws(Renderer& r, const glm::dvec3& eye) {
    std::vector<uint32_t> opaque, blended;
    for (uint32_t i = 0; i < r.draws.size(); ++i)
        (r.draws[i].blend ? blended : opaque).push_back(i);
    std::sort(opaque.begin(), opaque.end(),
              [&](uint32_t a, uint32_t b) { return r.draws[a].firstIndex < r.draws[b].firstIndex; });
    auto distance = [&](uint32_t i) { return blendDistance(r.bounds.at(i), eye); };
    std::stable_sort(blended.begin(), blended.end(),
                     [&](uint32_t a, uint32_t b) { return distance(a) > distance(b); });
    opaque.insert(opaque.end(), blended.begin(), blended.end());
    r.drawOrder = std::move(opaque);
}

// Set 1 of each material: its textures (material_textures.h), white where it has none.
static void createMaterialSets(Renderer& r, const Scene& scene) {
    for (const Material& m : scene.materials) {
        VkDescriptorSet set = allocateSet(*r.ctx, r.descriptorPool, r.library->materialSetLayout);
        for (const MaterialTexture& t : kMaterialTextures)
            writeImageBinding(*r.ctx, set, t.binding, textureDescriptor(r.textures, m.*t.index));
        r.materialSets.push_back(set);
    }
}

// The switches a renderer turns on whatever the lights and materials: its meshes' (taken once) and, when made
// with everyEffect, every effect but vertex colors (RendererOptions says why).
static uint32_t forcedSwitches(const Renderer& r) {
    return r.geometryEffects | (r.everyEffect ? PL_EFFECT_ALL & ~uint32_t(PL_EFFECT_VERTEX_COLOR) : 0u);
}

Effects effectsOf(const Renderer& r, const Scene& scene) {
    Effects e = effectsOf(scene, r.bounds, forcedSwitches(r));
    if (!r.lightLists) e.switches &= ~uint32_t(PL_EFFECT_LIGHT_LISTS);
    return e;
}

PreparedRenderer prepareRenderer(const Scene& scene, const FrameSettings& settings,
                                 const RendererOptions& options) noexcept {
    PreparedRenderer p;
    try {
        p.bounds = drawBounds(scene);
        p.geometryEffects = geometryEffects(scene);
        p.meshPassesDone = true;
        if (options.everyEffect || !options.lightLists) return p; // the tests' renderers draw other keys
        const Effects effects = effectsOf(scene, p.bounds, p.geometryEffects);
        p.spirv = prespecializeModules(options.pipelineCachePath,
                                       pipelineKey(settings, effects, settings.variant.interp));
    } catch (...) {
        // The renderer does for itself what is missing.
    }
    return p;
}

VkPipeline pipelineFor(Renderer& r, const PipelineKey& key) {
    return pipelineFor(*r.library, key,
                       std::any_of(r.draws.begin(), r.draws.end(), [](const auto& d) { return d.blend; }));
}

void createRenderer(Renderer& r, Context& ctx, const Scene& scene, const RendererOptions& options) {
    r.ctx = &ctx;
    r.worldOffset = scene.camera.position;

    r.mergeDraws = options.mergeDraws;
    // The two passes over every triangle: the ones a thread prepared while the device started, or run here,
    // read-only, on the second core while this one fills the device's buffers (a million-triangle scene's
    // 25 ms; a small scene's take no thread). Blended draws are laid out by their bounds (deviceDrawOrder),
    // so a scene with them waits for the bounds first.
    PreparedRenderer* prepared = options.prepared;
    const bool passesPrepared =
        prepared && prepared->meshPassesDone && prepared->bounds.size() == scene.draws.size();
    auto meshPasses =
        std::async(!passesPrepared && scene.triangleCount() >= kParallelGrain ? std::launch::async
                                                                              : std::launch::deferred,
                   [&scene] { return std::pair(drawBounds(scene), geometryEffects(scene)); });
    auto takeMeshPasses = [&] {
        if (passesPrepared) {
            r.bounds = std::move(prepared->bounds);
            r.geometryEffects = prepared->geometryEffects;
        } else {
            std::tie(r.bounds, r.geometryEffects) = meshPasses.get();
        }
    };
    const bool boundsFirst =
        options.mergeDraws && std::any_of(scene.draws.begin(), scene.draws.end(), [&](const Draw& d) {
            return scene.materials.at(d.material).alphaMode == AlphaMode::Blend;
        });
    if (boundsFirst) takeMeshPasses();
    uploadGeometry(r, scene, options.deindexed, options.mergeDraws);
    if (!boundsFirst) takeMeshPasses();
    r.lightLists = options.lightLists;
    r.everyEffect = options.everyEffect;
    r.lightListStride = uint32_t(scene.lights.size()) + 1;
    updateMaterials(r, scene);

    r.textures = uploadTextures(ctx, scene, options.textureUploaded, options.stagedTextures);
    r.library = options.library;
    if (!r.library) {
        r.ownLibrary = std::make_unique<PipelineLibrary>();
        createPipelineLibrary(*r.ownLibrary, ctx, options.pipelineCachePath, options.noperspective);
        r.library = r.ownLibrary.get();
    }
    if (prepared) { // taken: a second renderer given it prepares for itself
        adoptSpecializedSpirv(r.library->spirvCache, std::move(prepared->spirv));
        *prepared = {};
    }
    const uint32_t frames = std::max(1u, options.framesInFlight);
    r.descriptorPool = createDescriptorPool(ctx, frames, uint32_t(scene.materials.size()));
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
        f.set = allocateSet(ctx, r.descriptorPool, r.library->setLayout);
        writeBufferBinding(ctx, f.set, PL_BINDING_FRAME, f.frame, sizeof(gpu::FrameData));
        writeBufferBinding(ctx, f.set, PL_BINDING_LIGHTS, f.lights, sizeof(gpu::LightData) * PL_MAX_LIGHTS);
        writeBufferBinding(ctx, f.set, PL_BINDING_LIGHT_LISTS, f.lightLists, listBytes);
        writeBufferBinding(ctx, f.set, PL_BINDING_DIAGNOSTICS, f.diagnostics, sizeof(gpu::DiagnosticsData));
        writeBufferBinding(ctx, f.set, PL_BINDING_FACE_NORMALS, r.faceNormals, r.faceNormals.size);
        writeBufferBinding(ctx, f.set, PL_BINDING_SCENE_TRIANGLES, r.sceneTriangles, r.sceneTriangles.size);
    }
}

void destroyRenderer(Renderer& r) {
    if (!r.ctx) return;
    Context& ctx = *r.ctx;
    vkDeviceWaitIdle(ctx.device);
    if (r.descriptorPool) vkDestroyDescriptorPool(ctx.device, r.descriptorPool, nullptr);
    if (r.ownLibrary) destroyPipelineLibrary(*r.ownLibrary); // a borrowed library stays its owner's
    destroyBuffer(ctx, r.vertices);
    destroyBuffer(ctx, r.surface);
    destroyBuffer(ctx, r.colors);
    destroyBuffer(ctx, r.indices);
    destroyBuffer(ctx, r.faceNormals);
    destroyBuffer(ctx, r.sceneTriangles);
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
    const glm::dmat4 viewProj =
        viewProjection(camera, r.worldOffset, double(settings.width) / double(settings.height));
    frame.viewProj = gpu::mat4(viewProj);
    frame.camera = v4(camera.position - r.worldOffset, settings.display ? settings.displayScale : 1.0);
    frame.ambient = v4(scene.ambient);
    frame.options =
        gpu::ivec4(int(scene.lights.size()),
                   settings.variant.specular == Specular::Phong ? PL_SPECULAR_PHONG : PL_SPECULAR_BLINN,
                   int(switchesFor(effects, settings)), 0);
    std::memcpy(target.frame.mapped, &frame, sizeof frame);
    std::memset(target.diagnostics.mapped, 0, sizeof(gpu::DiagnosticsData)); // counted afresh each frame
    orderDraws(r, camera.position);
    placeBlendedDraws(r, viewProj, settings);
    auto* lights = static_cast<gpu::LightData*>(target.lights.mapped);
    for (size_t i = 0; i < scene.lights.size() && i < PL_MAX_LIGHTS; ++i) {
        const Light& l = scene.lights[i];
        int type = l.type == LightType::Spot          ? PL_LIGHT_SPOT
                   : l.type == LightType::Directional ? PL_LIGHT_DIRECTIONAL
                                                      : PL_LIGHT_POINT;
        lights[i].position = v4(l.position - r.worldOffset);
        lights[i].direction = v4(l.direction);
        lights[i].intensity = v4(l.intensity);
        PL_LIGHT_TYPE(lights[i]) = float(type);
        PL_LIGHT_RANGE(lights[i]) = float(l.range);
        PL_LIGHT_COS_OUTER(lights[i]) = float(std::cos(l.outerCone));
        // Per light, in double, once: the spot's falloff scale (a narrow cone's cosines differ in their last
        // float digits) instead of a subtraction and a division per fragment.
        double coneWidth = std::max(std::cos(l.innerCone) - std::cos(l.outerCone), PL_GUARD_DENOMINATOR);
        lights[i].attenuation = v4(l.attenuation);
        PL_LIGHT_FALLOFF_SCALE(lights[i]) = float(1.0 / coneWidth);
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
    planRecordedDraws(r, lists);
}

void recordScene(Renderer& r, VkCommandBuffer cmd, const RenderTargets& t, const FrameSettings& settings,
                 VkPipeline pipeline, uint32_t frameIndex) {
    beginScenePass(cmd, t, settings.background, t.display ? 1 : 2);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.library->pipelineLayout, 0, 1,
                            &r.perFrame.at(frameIndex).set, 0, nullptr);
    const VkBuffer buffers[3] = {r.vertices.buffer, r.surface.buffer, r.colors.buffer};
    const VkDeviceSize offsets[3] = {0, 0, 0};
    const VkDeviceSize strides[3] = {sizeof(Vertex), r.perVertexSurface ? sizeof(SurfaceVertex) : 0,
                                     r.perVertexColor ? sizeof(ColorVertex) : 0};
    vkCmdBindVertexBuffers2(cmd, 0, 3, buffers, offsets, nullptr, strides);
    if (!r.deindexed) vkCmdBindIndexBuffer(cmd, r.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    if (r.drawOrder.size() != r.draws.size()) {
        orderDraws(r, r.worldOffset);
        planRecordedDraws(r, static_cast<const uint32_t*>(r.perFrame.at(frameIndex).lightLists.mapped));
    }
    uint32_t boundMaterial = UINT32_MAX;
    for (const Renderer::RecordedDraw& run : r.recorded) {
        const Renderer::DrawCall& d = r.draws[run.draw];
        if (d.blend) {
            const auto& twins = r.library->blendTwin;
            auto twin = twins.find(pipeline);
            if (twin != twins.end() && twin->second != pipeline) {
                pipeline = twin->second; // the blended draws come last: switched once
                vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
            }
        }
        if (d.materialIndex != boundMaterial) {
            vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.library->pipelineLayout, 1, 1,
                                    &r.materialSets.at(d.materialIndex), 0, nullptr);
            vkCmdSetCullMode(cmd, d.cull);
            boundMaterial = d.materialIndex;
        }
        gpu::MaterialPush push = d.material;
        PL_MATERIAL_FIRST_TRIANGLE(push) = int(run.firstIndex / 3);
        vkCmdPushConstants(cmd, r.library->pipelineLayout,
                           VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
        if (r.deindexed) // firstIndex keeps gl_VertexIndex / 3 the device's triangle
            vkCmdDraw(cmd, run.indexCount, 1, run.firstIndex, 0);
        else
            vkCmdDrawIndexed(cmd, run.indexCount, 1, run.firstIndex, 0, 0);
    }
    endScenePass(cmd, t);
    // The fragment stage's count of non-finite colors, for the host to read once the frame's fence signals.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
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
            recordReadback(cmd, t, settings.ids);
        });
    } catch (...) {
        destroyTargets(ctx, t);
        throw;
    }
    // The attachments are read back: gone before the frame's host copy is made, so that the two do not add
    // up in a big frame's peak.
    for (Texture* attachment : {&t.color, &t.ids, &t.colorMS, &t.idsMS, &t.depth})
        destroyTexture(ctx, *attachment);
    GpuFrame frame;
    frame.color = Image(W, H);
    if (settings.ids) frame.ids.resize(size_t(W) * H);
    const float* rgba = static_cast<const float*>(t.readback.mapped);
    for (size_t i = 0; i < size_t(W) * H; ++i)
        for (int k = 0; k < 3; ++k)
            frame.color.rgb[i * 3 + size_t(k)] = rgba[i * 4 + size_t(k)];
    if (settings.ids)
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
