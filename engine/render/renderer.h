#pragma once
// The GPU renderer: the scene's buffers, one pipeline per shading variant, and the frame recorded with
// dynamic rendering into float color + triangle-id + depth targets. The headless command and the viewer share
// it.
#include "render/camera_matrices.h"
#include "render/effects.h"
#include "render/gpu_textures.h"
#include "render/pipelines.h"
#include "render/targets.h"
#include "core/image.h"
#include "scene/scene.h"
#include "shaderc/shader_variants.h"
#include "core/shading.h"
#include "vulkan/vk_resources.h"

#include "../../shaders/shared_types.h"

#include <cmath>
#include <map>
#include <memory>
#include <functional>
#include <string>
#include <vector>

namespace pl {

// What a thread worked out for a renderer while the device was starting (prepareRenderer): the passes over
// the mesh, and the frame's modules, specialized or read from their folder and validated. createRenderer
// takes it instead of doing the same work again on the critical path.
struct PreparedRenderer {
    bool meshPassesDone = false;
    std::vector<Bounds> bounds; // drawBounds
    uint32_t geometryEffects = 0;
    SpecializedSpirvCache spirv; // adopted by the library the renderer draws with
};

struct RendererOptions {
    std::string pipelineCachePath; // empty: $XDG_CACHE_HOME/phonglab or ~/.cache/phonglab; "-": no disk cache
    uint32_t framesInFlight = 1;   // one set of uniform buffers per frame the viewer keeps in flight
    bool lightLists = true;        // per-draw light lists; off: every draw loops over every light
    // Evaluate every effect whatever the scene uses: the test that proves a switched-off effect is exactly
    // neutral draws with this and without. All but vertex colors: off only where every COLOR_0 is exactly
    // white, the switch multiplies by exactly 1, while the on path multiplies by white interpolated across
    // the triangle, which the rasterizer may round 1 ULP off 1 (lab08: 2 ULP in 3,489 of 36,864 channels).
    // Off is the exact one there, and comparing with on would test the interpolator, not the switch.
    bool everyEffect = false;
    // Draw every corner as its own vertex even where the scene shares them, as a scene with a vanishing
    // normal is drawn: for the test that proves both give the same pixels and ids.
    bool deindexed = false;
    NoPerspectivePath noperspective = NoPerspectivePath::Auto;
    // Told of each texture image once the device holds it (gpu_textures.h): the caller may free it there.
    std::function<void(const TextureLevels&)> textureUploaded;
    // Textures through the staging buffers even where a CPU device could take them in place: for the test
    // that proves both give the same frames.
    bool stagedTextures = false;
    // One recorded draw per scene draw, in the scene's order, instead of merged ones (docs/architecture.md,
    // "Merged draws"): for the test that proves both give the same frames, and `--separate-draws` to measure
    // what merging saves.
    bool mergeDraws = true;
    // Draw with this library's layouts, pipeline cache and pipelines (made with the same noperspective path,
    // and outliving the renderer) instead of its own: `render --out-dir` draws many scenes with the pipelines
    // built once.
    PipelineLibrary* library = nullptr;
    // Made for this scene, on another thread, before the renderer (prepareRenderer); createRenderer takes it
    // and leaves it empty, its modules adopted by whichever library the renderer draws with.
    PreparedRenderer* prepared = nullptr;
};

struct Renderer {
    Context* ctx = nullptr;
    std::vector<VkDescriptorSet> materialSets; // one per scene material
    VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
    using PipelineKey = pl::PipelineKey;

    // The scene's vertices as the scene shares them, with its index buffer; or, where a vertex normal
    // vanishes, de-indexed (vertex 3t + k is corner k of triangle t, and no index buffer), so that the vertex
    // stage finds the face normal by gl_VertexIndex / 3. Binding 0: one Vertex each.
    Buffer vertices, indices;
    bool deindexed = false;
    // Binding 1: one SurfaceVertex per vertex where the scene has textures, else one.
    Buffer surface;
    bool perVertexSurface = false;
    // Binding 2: one ColorVertex per vertex where the scene has vertex colors, else one.
    Buffer colors;
    bool perVertexColor = false;
    // Each triangle's face normal, three floats (PL_BINDING_FACE_NORMALS), read by gl_PrimitiveID.
    Buffer faceNormals;
    // The device's triangles: the opaque draws' grouped by material (in the scene's order within a material),
    // then the blended draws' in the scene's order, so that one call can record a material's draws. Where
    // that is another order than the scene's, sceneTriangles names each one's scene triangle.
    std::vector<uint32_t> deviceFirstIndex; // per scene draw: where its corners start on the device
    Buffer sceneTriangles;
    bool reordered = false;
    // Uniforms per frame in flight, so that the host never writes a buffer the GPU may still read.
    struct FrameUniforms {
        Buffer frame, lights, lightLists, diagnostics; // diagnostics: DiagnosticsData, written by the GPU
        VkDescriptorSet set = VK_NULL_HANDLE;
    };
    std::vector<FrameUniforms> perFrame;
    struct DrawCall {
        uint32_t firstIndex, indexCount; // the scene's Draw, firstIndex in the device's order
        gpu::MaterialPush material;
        VkCullModeFlags cull;
        bool blend = false; // alphaMode BLEND: after the opaque draws, back to front, by the blend pipeline
        uint32_t materialIndex = 0; // the scene's, whose set 1 the draw binds
    };
    std::vector<DrawCall> draws; // per scene draw
    // The draws in the order a frame records them: opaque and masked ones first in the device's order, then
    // the blended ones, farthest first from the camera of the last updateUniforms.
    std::vector<uint32_t> drawOrder;
    // What a frame records: runs of draws next to each other in drawOrder and on the device, with the same
    // material and the same light list, each one call (the first draw's push constants).
    struct RecordedDraw {
        uint32_t firstIndex, indexCount;
        uint32_t draw; // one of the run's, in draws: its material and light list are the run's
    };
    std::vector<RecordedDraw> recorded;
    // Where each blended draw can touch this frame's target, in pixels (empty for the others): blended draws
    // whose footprints do not overlap may be recorded in another order (docs/architecture.md, "Merged
    // draws").
    struct Footprint {
        double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY; // empty
    };
    std::vector<Footprint> footprints;
    bool mergeDraws = true;
    GpuTextures textures;
    // The layouts, the pipeline cache and the pipelines: its own, or RendererOptions::library.
    PipelineLibrary* library = nullptr;
    std::unique_ptr<PipelineLibrary> ownLibrary;
    std::vector<Bounds> bounds;   // per draw, for its light list
    uint32_t geometryEffects = 0; // PL_EFFECT_* of the meshes, taken once (effects.h)
    bool lightLists = true;
    bool everyEffect = false;
    uint32_t lightListStride = 1; // 1 + light count words per draw: [count, indices...]
    // Subtracted from every world position in double on the host (the camera's position at load), so that
    // the float vertex streams and the lighting run on small camera-relative numbers.
    glm::dvec3 worldOffset{0.0};
};

void createRenderer(Renderer& r, Context& ctx, const Scene& scene, const RendererOptions& options = {});

// The mesh passes, and the modules the scene's frame in `settings` will need, specialized or read ahead on
// the caller's thread (new ones into the folder beside the pipeline cache), so that the renderer made with
// them runs neither pass nor SPIRV-Tools on the critical path: for the load thread while the device starts
// (docs/specialization.md, "Ahead of the frame"). The modules are a guess made without the device; a wrong
// one, or one that fails, costs only its time.
PreparedRenderer prepareRenderer(const Scene& scene, const FrameSettings& settings,
                                 const RendererOptions& options) noexcept;
void destroyRenderer(Renderer& r);

// The scene's effect set as this renderer draws it: with its draws' bounds, without light lists where it was
// made without them, and every effect where it was made with everyEffect.
Effects effectsOf(const Renderer& r, const Scene& scene);

// The pipeline for a key from the renderer's library, built on first use, with its blending twin where the
// scene has blended draws.
VkPipeline pipelineFor(Renderer& r, const PipelineKey& key);

// Materials into the per-draw push constants, after an edit.
void updateMaterials(Renderer& r, const Scene& scene);

// Camera and lights into the uniform buffers; call again when they move.
void updateUniforms(Renderer& r, const Scene& scene, const Effects& effects, const Camera& camera,
                    const FrameSettings& settings, uint32_t frameIndex = 0);

// Fragments of the frame last drawn with these uniforms whose color was NaN or infinite (read after its
// fence).
uint32_t nonFiniteFragments(const Renderer& r, uint32_t frameIndex = 0);

// Records the scene pass into targets, leaving color and ids in TRANSFER_SRC layout.
void recordScene(Renderer& r, VkCommandBuffer cmd, const RenderTargets& targets,
                 const FrameSettings& settings, VkPipeline pipeline, uint32_t frameIndex = 0);

struct GpuFrame {
    Image color;
    std::vector<uint32_t> ids;
};

// The headless path: upload, draw, read back, wait.
GpuFrame renderFrame(Renderer& r, const Scene& scene, const FrameSettings& settings);

} // namespace pl
