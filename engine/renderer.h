#pragma once
// The GPU renderer: the scene's buffers, one pipeline per shading variant, and the frame recorded with
// dynamic rendering into float color + triangle-id + depth targets. The headless command and the viewer share
// it.
#include "effects.h"
#include "gpu_textures.h"
#include "image.h"
#include "scene.h"
#include "shader_variants.h"
#include "shading.h"
#include "vk_resources.h"

#include "../shaders/shared_types.h"

#include <map>
#include <string>
#include <vector>

namespace pl {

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
    // Borrow the layouts, the pipeline cache and the pipelines of another renderer made with the same
    // options, which must outlive this one: `render --out-dir` draws many scenes with the pipelines built
    // once.
    struct Renderer* library = nullptr;
};

// The targets one frame renders into. Analysis targets (headless output, tests, accuracy): linear RGBA32F
// color, so that the PFM is unclamped, and a triangle-id attachment. Display targets (the viewer, frame
// timing): RGBA8 color and no ids, the format a window shows, at a third of the bytes per pixel.
struct RenderTargets {
    Texture color, ids, depth;
    // With MSAA: the multisampled attachments, resolved into color and ids (average, and sample 0 for ids).
    Texture colorMS, idsMS;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    bool display = false;
    // The color image is a swapchain's (the viewer draws on it directly): it is left a color attachment for
    // what is drawn over it, not made ready for a copy.
    bool onSwapchain = false;
    Buffer readback; // color then ids, host-visible, for the headless path
};

constexpr VkFormat kDisplayFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kIdFormat = VK_FORMAT_R32_UINT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct Renderer {
    Context* ctx = nullptr;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;         // set 0, per frame
    VkDescriptorSetLayout materialSetLayout = VK_NULL_HANDLE; // set 1, per material: its textures
    std::vector<VkDescriptorSet> materialSets;                // one per scene material
    VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
    VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
    VkPipelineCache pipelineCache = VK_NULL_HANDLE;
    std::string pipelineCachePath;
    bool pipelineCacheDirty = false;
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
        bool primitiveId = true;                 // ShaderKey::primitiveId
        bool blend = false;
        auto operator<=>(const PipelineKey&) const = default;
    };
    std::map<PipelineKey, VkPipeline> pipelines;
    std::string
        shaderDir; // empty: pipelines come from the embedded SPIR-V; else compiled from here (after F5)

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
    // Uniforms per frame in flight, so that the host never writes a buffer the GPU may still read.
    struct FrameUniforms {
        Buffer frame, lights, lightLists, diagnostics; // diagnostics: DiagnosticsData, written by the GPU
        VkDescriptorSet set = VK_NULL_HANDLE;
    };
    std::vector<FrameUniforms> perFrame;
    struct DrawCall {
        uint32_t firstIndex, indexCount; // the scene's Draw
        gpu::MaterialPush material;
        VkCullModeFlags cull;
        bool blend = false; // alphaMode BLEND: after the opaque draws, back to front, by the blend pipeline
        uint32_t materialIndex = 0; // the scene's, whose set 1 the draw binds
    };
    std::vector<DrawCall> draws;
    // The draws in the order a frame records them: opaque and masked ones first, then the blended ones,
    // farthest first from the camera of the last updateUniforms.
    std::vector<uint32_t> drawOrder;
    GpuTextures textures;
    // Each opaque pipeline's twin for blended draws (same variant, blending on, no depth or id writes).
    std::map<VkPipeline, VkPipeline> blendTwin;
    Renderer* library = nullptr;  // RendererOptions::library: whose layouts, cache and pipelines these are
    std::vector<Bounds> bounds;   // per draw, for its light list
    uint32_t geometryEffects = 0; // PL_EFFECT_* of the meshes, taken once (effects.h)
    bool lightLists = true;
    bool everyEffect = false;
    bool noperspectiveBySmooth = false; // noperspective carried by smooth (NoPerspectivePath, resolved)
    uint32_t lightListStride = 1;       // 1 + light count words per draw: [count, indices...]
    // World offset subtracted in double on the host, so lighting runs on small camera-relative numbers.
    glm::dvec3 origin{0.0};
};

void createRenderer(Renderer& r, Context& ctx, const Scene& scene, const RendererOptions& options = {});

// Whether the device's own noperspective qualifier is wrong on triangles its clipper cuts: Mesa's lavapipe
// (22.3 gives wrong values past the frustum's sides and NaN where a triangle crosses the camera plane), so
// Auto carries noperspective by smooth there (docs/interpolation.md).
bool clipsNoPerspectiveWrongly(const Context& ctx);
bool noperspectiveBySmooth(const Context& ctx, NoPerspectivePath path);

// The shader modules of a pipeline, as this renderer builds them (the viewer's F5 compiles the same).
ShaderKey shaderKey(const Renderer& r, const Renderer::PipelineKey& key, ShaderStage stage);
void destroyRenderer(Renderer& r);

// The scene's effect set as this renderer draws it: with its draws' bounds, without light lists where it was
// made without them, and every effect where it was made with everyEffect.
Effects effectsOf(const Renderer& r, const Scene& scene);

// Which pipeline a frame needs: its variant, and either the scene's effect set or the uber pipeline.
Renderer::PipelineKey pipelineKey(const FrameSettings& settings, const Effects& effects, Interp interp);
// The pipeline for a key, built on first use.
VkPipeline pipelineFor(Renderer& r, const Renderer::PipelineKey& key);
VkPipeline buildPipeline(Renderer& r, const std::vector<uint32_t>& vertexSpirv,
                         const std::vector<uint32_t>& fragmentSpirv, const Renderer::PipelineKey& key);
void savePipelineCache(Renderer& r);

// Materials into the per-draw push constants, after an edit.
void updateMaterials(Renderer& r, const Scene& scene);

// Camera and lights into the uniform buffers; call again when they move.
void updateUniforms(Renderer& r, const Scene& scene, const Effects& effects, const Camera& camera,
                    const FrameSettings& settings, uint32_t frameIndex = 0);

// Fragments of the frame last drawn with these uniforms whose color was NaN or infinite (read after its
// fence).
uint32_t nonFiniteFragments(const Renderer& r, uint32_t frameIndex = 0);

// Clip-space matrix of the camera (docs/scenes.md), reverse-Z, for an origin-relative world. Double
// precision.
glm::dmat4 viewProjection(const Camera& camera, const glm::dvec3& origin, double aspect);
// Its two factors: world (less origin) to camera, and camera to clip space. Lab shaders take them apart, as
// the framework's View and Projection.
glm::dmat4 cameraView(const Camera& camera, const glm::dvec3& origin);
glm::dmat4 cameraProjection(const Camera& camera, double aspect);

RenderTargets createTargets(Context& ctx, const FrameSettings& settings);
void destroyTargets(Context& ctx, RenderTargets& targets);

// Records the scene pass into targets, leaving color and ids in TRANSFER_SRC layout.
void recordScene(Renderer& r, VkCommandBuffer cmd, const RenderTargets& targets,
                 const FrameSettings& settings, VkPipeline pipeline, uint32_t frameIndex = 0);

// The scene pass's frame around the draws, for the lab shaders' pipeline too: targets cleared (color to the
// background, ids to kBackgroundId, depth to the far plane), rendering begun with that many color attachments
// (1: color only), the viewport set with +y up; and at its end color and ids in TRANSFER_SRC layout.
void beginScenePass(VkCommandBuffer cmd, const RenderTargets& targets, const glm::dvec3& background,
                    uint32_t colorAttachments);
void endScenePass(VkCommandBuffer cmd, const RenderTargets& targets);

// Copies color (and ids) of targets into their readback buffer, visible to the host once the submit's fence
// is done.
void recordReadback(VkCommandBuffer cmd, const RenderTargets& targets, bool ids);

struct GpuFrame {
    Image color;
    std::vector<uint32_t> ids;
};

// The headless path: upload, draw, read back, wait.
GpuFrame renderFrame(Renderer& r, const Scene& scene, const FrameSettings& settings);

} // namespace pl
