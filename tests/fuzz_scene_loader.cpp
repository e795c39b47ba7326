// libFuzzer target for the scene loader: any bytes in, either a scene or a pl::Error out; never a crash, a
// leak or a sanitizer report. Built by the `fuzz` preset (clang); run with tools/fuzz.sh.
#include "error.h"
#include "scene.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string baseDir = std::filesystem::temp_directory_path().string(); // external URIs: none
    try {
        pl::Scene scene = pl::loadSceneFromMemory("fuzz.gltf", data, size, baseDir);
        // Touch what the renderers read, so that bad data cannot hide behind an unused field.
        volatile double sink = 0;
        for (const auto& p : scene.positions)
            sink = sink + p.x + p.y + p.z;
        for (const auto& d : scene.draws)
            sink = sink + double(scene.materials.at(d.material).shininess);
    } catch (const pl::Error&) {
    }
    return 0;
}
