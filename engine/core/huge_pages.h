#pragma once
// Big buffers written once, whole (files, decoded textures and their levels, the loader's arrays,
// host-visible device memory), asked for in 2 MiB pages where the system offers them on request (Linux's
// transparent huge pages in "madvise" mode): a 16 MiB level then costs 8 page faults instead of 4,096, which
// were a third of a textured model's process on lavapipe (docs/architecture.md, "Memory"). Elsewhere, or
// under 2 MiB, nothing.
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

namespace pl {

// The pages of [data, data + bytes) that are whole 2 MiB pages, asked for as such before they are touched.
void adviseHugePages(void* data, size_t bytes) noexcept;

// Room for n elements in v, where it must grow, in memory advised before anything is written to it.
template <class T> void reserveOnHugePages(std::vector<T>& v, size_t n) {
    if (v.capacity() >= n) return;
    std::vector<T> fresh;
    fresh.reserve(n); // allocated, not yet touched
    adviseHugePages(fresh.data(), n * sizeof(T));
    fresh.insert(fresh.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
    v.swap(fresh);
}

// v.resize(n, value), where it grows, in such memory.
template <class T> void resizeOnHugePages(std::vector<T>& v, size_t n, const T& value = T()) {
    reserveOnHugePages(v, n);
    v.resize(n, value);
}

} // namespace pl
