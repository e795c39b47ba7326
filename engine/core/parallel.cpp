#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace pl {

void runParallel(size_t count, const std::function<void(size_t)>& job) {
    std::vector<std::exception_ptr> failed(count);
    std::atomic<size_t> next{0};
    auto worker = [&] {
        for (size_t i = next++; i < count; i = next++)
            try {
                job(i);
            } catch (...) {
                failed[i] = std::current_exception();
            }
    };
    const size_t threads = std::min<size_t>(count, std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t)
        pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool)
        t.join();
    for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);
}

void forEachChunk(size_t count, size_t grain, const std::function<void(size_t, size_t)>& chunk) {
    const size_t chunks = count < grain ? 1 : std::max(1u, std::thread::hardware_concurrency());
    runParallel(chunks, [&](size_t k) { chunk(count * k / chunks, count * (k + 1) / chunks); });
}

} // namespace pl
