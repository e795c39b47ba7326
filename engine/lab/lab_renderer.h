#pragma once
// A lab program's pipeline over a scene (docs/lab-shaders.md): the scene's triangles as the framework's
// vertices (v_position, v_normal, v_texture_coord, v_color), each draw in its own object space with Model
// taking it to the world, and the program's default uniform block written per draw from the frame's state.
// The viewer draws with it in place of phonglab's own pipelines; the grader reads its frames back.
#include "lab/lab_program.h"
#include "lab/lab_uniforms.h"
#include "core/error.h"
#include "render/targets.h"

namespace pl {

struct LabRenderer {
    Context* ctx = nullptr;
    LabProgram program;
    LabBindings bindings;
    VkFormat colorFormat = kColorFormat;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
    Buffer vertices; // LabVertex, three per triangle
    struct DrawCall {
        uint32_t firstVertex, vertexCount;
        glm::dvec3 center; // the object space's origin in the world: Model translates by it
        LabMaterial material;
        VkCullModeFlags cull;
    };
    std::vector<DrawCall> draws;
    VkDeviceSize sliceBytes = 0; // one draw's uniform block, aligned for a dynamic offset
    struct FrameUniforms {
        Buffer block;
        VkDescriptorSet set = VK_NULL_HANDLE;
    };
    std::vector<FrameUniforms> perFrame;
    double frameTimeoutSeconds = 30; // renderLabFrame's limit
};

// The scene's geometry and uniform buffers for `framesInFlight` frames, drawing into `colorFormat`
// (kColorFormat for read-back frames, kDisplayFormat for the viewer).
void createLabRenderer(LabRenderer& r, Context& ctx, const Scene& scene, VkFormat colorFormat,
                       uint32_t framesInFlight = 1);
void destroyLabRenderer(LabRenderer& r);

// Builds the pipeline of a compiled program, replacing the one before. Throws pl::Error for an input phonglab
// cannot feed ("FILE: input 'x' ...").
void setLabProgram(LabRenderer& r, LabProgram program, LabBindings bindings);

// The frame's state for every draw's uniforms.
void updateLabUniforms(LabRenderer& r, const LabFrameState& frame, uint32_t frameIndex = 0);

// The lab frame's state from the viewer's or the grader's: the camera's matrices for this aspect, the light.
LabFrameState labFrameState(const Scene& scene, const Camera& camera, const Light& light, double aspect);

// Records the draws into targets (color and depth), leaving color in TRANSFER_SRC layout.
void recordLabScene(LabRenderer& r, VkCommandBuffer cmd, const RenderTargets& targets,
                    const glm::dvec3& background, uint32_t frameIndex = 0);

// Headless: one frame of this state into float color, read back. Throws LabFrameTimeout when the frame is not
// done within r.frameTimeoutSeconds: the device is then still running the shader, and only ending the process
// stops it.
struct LabFrameTimeout : Error {
    using Error::Error;
};
Image renderLabFrame(LabRenderer& r, const LabFrameState& frame, uint32_t width, uint32_t height);

} // namespace pl
