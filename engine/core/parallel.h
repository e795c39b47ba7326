#pragma once
// Work spread over the machine's cores, for the loaders: images decoded side by side, a big mesh's
// per-triangle passes in chunks.
#include <cstddef>
#include <functional>

namespace pl {

// Vertices or triangles from which a pass over a mesh is worth a thread per core.
constexpr size_t kParallelGrain = size_t(1) << 16;

// Runs job(0) ... job(count - 1) on the machine's cores; the first job (by index) that threw is rethrown, so
// that a scene with two broken images always names the same one.
void runParallel(size_t count, const std::function<void(size_t)>& job);

// chunk(begin, end) over [0, count) in one chunk per core, or in one call on this thread below `grain`
// items, where a thread would cost more than it saves.
void forEachChunk(size_t count, size_t grain, const std::function<void(size_t, size_t)>& chunk);

} // namespace pl
