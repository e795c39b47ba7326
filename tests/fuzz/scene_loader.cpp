// libFuzzer target for the scene loader: any bytes in, either a scene or a pl::Error out; never a crash, a
// leak or a sanitizer report. tinygltf's implementation is compiled into the target, instrumented. Built by
// the `fuzz` preset (clang); run with tools/scripts/dev/fuzz.sh scene.
#include "core/error.h"
#include "touch_scene.h"
#include "scene/scene.h"
#include "scene/load_scene.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>

namespace {

// The scene's folder: one small .bin, so that inputs naming an external buffer reach the file path too.
std::string sceneFolder() {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / "phonglab-fuzz-scene";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "data.bin", std::ios::binary) << std::string(256, '\x3f');
    return dir.string();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string baseDir = sceneFolder();
    try {
        pl::Scene scene = pl::loadSceneFromMemory("fuzz.gltf", data, size, baseDir);
        touchScene(scene);
    } catch (const pl::Error&) {
    }
    return 0;
}
