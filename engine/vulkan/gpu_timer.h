#pragma once
// GPU time between points of a command buffer, from timestamp queries: phonglab bench's frames and the
// viewer's passes measure the same way (docs/bench.md).
#include "vulkan/vk_context.h"

#include <vector>

namespace pl {

struct GpuTimer {
    VkQueryPool pool = VK_NULL_HANDLE;
    uint32_t points = 0;
};

GpuTimer createGpuTimer(Context& ctx, uint32_t points);
void destroyGpuTimer(Context& ctx, GpuTimer& timer);

// Recorded first in a command buffer that marks the timer's points.
void resetGpuTimer(VkCommandBuffer cmd, const GpuTimer& timer);
// The time at `point`, once the commands before it reach `stage`.
void markGpuTime(VkCommandBuffer cmd, const GpuTimer& timer, uint32_t point, VkPipelineStageFlags2 stage);

// Milliseconds between each point and the next (points - 1 of them). With wait, blocks until the marks are
// written; without, false while they are not.
bool readGpuTimer(Context& ctx, const GpuTimer& timer, bool wait, std::vector<double>& intervalsMs);

} // namespace pl
