#include "vulkan/gpu_timer.h"

#include <cstdint>

namespace pl {

GpuTimer createGpuTimer(Context& ctx, uint32_t points) {
    GpuTimer timer;
    VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    q.queryType = VK_QUERY_TYPE_TIMESTAMP;
    q.queryCount = points;
    PL_VK(vkCreateQueryPool(ctx.device, &q, nullptr, &timer.pool));
    timer.points = points;
    return timer;
}

void destroyGpuTimer(Context& ctx, GpuTimer& timer) {
    if (timer.pool) vkDestroyQueryPool(ctx.device, timer.pool, nullptr);
    timer = GpuTimer{};
}

void resetGpuTimer(VkCommandBuffer cmd, const GpuTimer& timer) {
    vkCmdResetQueryPool(cmd, timer.pool, 0, timer.points);
}

void markGpuTime(VkCommandBuffer cmd, const GpuTimer& timer, uint32_t point, VkPipelineStageFlags2 stage) {
    vkCmdWriteTimestamp2(cmd, stage, timer.pool, point);
}

bool readGpuTimer(Context& ctx, const GpuTimer& timer, bool wait, std::vector<double>& intervalsMs) {
    std::vector<uint64_t> ticks(timer.points);
    const VkQueryResultFlags flags = VK_QUERY_RESULT_64_BIT | (wait ? VK_QUERY_RESULT_WAIT_BIT : 0);
    const VkResult result =
        vkGetQueryPoolResults(ctx.device, timer.pool, 0, timer.points, ticks.size() * sizeof(uint64_t),
                              ticks.data(), sizeof(uint64_t), flags);
    if (result == VK_NOT_READY) return false;
    PL_VK(result);
    // A queue may write fewer than 64 valid bits: the difference is taken within them, so that a counter
    // that wraps between two marks still gives the time between them.
    const uint32_t bits = ctx.timestampValidBits;
    const uint64_t mask = bits == 0 || bits >= 64 ? ~0ull : (1ull << bits) - 1;
    const double msPerTick = double(ctx.properties.limits.timestampPeriod) * 1e-6;
    intervalsMs.resize(timer.points > 0 ? timer.points - 1 : 0);
    for (size_t i = 0; i + 1 < ticks.size(); ++i)
        intervalsMs[i] = double((ticks[i + 1] - ticks[i]) & mask) * msPerTick;
    return true;
}

} // namespace pl
