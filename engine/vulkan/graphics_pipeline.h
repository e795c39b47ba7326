#pragma once
// The graphics-pipeline state every phonglab pipeline shares, once: triangle lists, one viewport and scissor
// (dynamic), filled polygons with a dynamic cull mode and counter-clockwise fronts (the negative-height
// viewport keeps glTF's meaning), reverse-Z depth, dynamic rendering into the given formats. phonglab's own
// pipelines (pipelines.cpp) and the lab shaders' (lab_renderer.cpp) differ only in what this takes.
#include "vulkan/vk_context.h"

#include <cstdint>
#include <span>
#include <vector>

namespace pl {

struct GraphicsPipelineDesc {
    const std::vector<uint32_t>* vertexSpirv = nullptr;
    const std::vector<uint32_t>* fragmentSpirv = nullptr;
    const VkSpecializationInfo* specialization = nullptr; // both stages'
    std::span<const VkVertexInputBindingDescription> bindings;
    std::span<const VkVertexInputAttributeDescription> attributes;
    std::span<const VkFormat> colorFormats;
    std::span<const VkPipelineColorBlendAttachmentState> blend; // one per color format
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
    bool depthWrite = true;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    std::span<const VkDynamicState> dynamicStates; // viewport, scissor and cull mode at least
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipelineCache cache = VK_NULL_HANDLE;
};

// Makes the shader modules, the pipeline, and frees the modules again; throws pl::Error on failure.
VkPipeline createGraphicsPipeline(Context& ctx, const GraphicsPipelineDesc& desc);

} // namespace pl
