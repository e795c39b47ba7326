// libFuzzer target for the PNG and PFM readers of `phonglab diff` and the PNG and JPEG texture decoder of the
// scene loaders: any bytes in, an image or a pl::Error out.
// Built by the `fuzz` preset (clang); run with tools/scripts/dev/fuzz.sh image.
#include "core/error.h"
#include "core/image.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        pl::Image image = pl::decodeImage("fuzz", std::vector<unsigned char>(data, data + size));
        volatile float sink = 0;
        for (float v : image.rgb)
            sink = sink + v;
    } catch (const pl::Error&) {
    }
    try {
        pl::Rgba8Image texture = pl::decodeTexture("fuzz", std::vector<unsigned char>(data, data + size));
        volatile uint8_t sink = 0;
        for (uint8_t v : texture.rgba)
            sink = uint8_t(sink + v);
    } catch (const pl::Error&) {
    }
    return 0;
}
