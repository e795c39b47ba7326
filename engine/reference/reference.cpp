#include "reference/reference.h"
#include "core/error.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace pl {

ReferenceFrame renderReference(const Scene& scene, const FrameSettings& settings,
                               const ReferenceOptions& options) {
    const uint32_t W = settings.width, H = settings.height;
    ReferenceFrame frame;
    frame.color = Image(W, H);
    frame.ids.assign(size_t(W) * H, kBackgroundId);
    if (!scene.textures.empty()) frame.allowance.assign(size_t(W) * H * 3, 0.0f);
    if (options.hits) frame.hits.assign(size_t(W) * H, glm::dvec2(0.0));
    const Tracer tracer(scene, settings, options);

    auto traceRow = [&](uint32_t y) {
        std::vector<uint32_t> stack;
        for (uint32_t x = 0; x < W; ++x) {
            const size_t pixel = size_t(y) * W + x;
            const Tracer::Pixel p = tracer.trace(x, y, stack);
            for (int k = 0; k < 3; ++k)
                frame.color.at(x, y)[k] = float(p.color[k]);
            if (!frame.allowance.empty())
                for (int k = 0; k < 3; ++k)
                    frame.allowance[pixel * 3 + size_t(k)] = float(p.allowance[k]);
            frame.ids[pixel] = p.id;
            if (options.hits) frame.hits[pixel] = p.hit;
        }
    };

    unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    std::atomic<uint32_t> nextRow{0};
    for (unsigned i = 0; i < threads; ++i)
        pool.emplace_back([&] {
            for (uint32_t y; (y = nextRow++) < H;)
                traceRow(y);
        });
    for (auto& th : pool)
        th.join();
    return frame;
}

PixelExplanation explainReferencePixel(const Scene& scene, const FrameSettings& settings, uint32_t x,
                                       uint32_t y, const ReferenceOptions& options) {
    if (x >= settings.width || y >= settings.height)
        throw Error("pixel " + std::to_string(x) + "," + std::to_string(y) + " is outside the " +
                    std::to_string(settings.width) + "x" + std::to_string(settings.height) + " frame");
    const Tracer tracer(scene, settings, options);
    std::vector<uint32_t> stack;
    PixelExplanation explanation;
    tracer.trace(x, y, stack, &explanation);
    return explanation;
}

} // namespace pl
