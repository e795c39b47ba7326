// libFuzzer target for the OBJ loader (tinyobjloader compiled in, instrumented): any bytes in, a scene or a
// pl::Error out. Built by the `fuzz` preset (clang); run with tools/scripts/dev/fuzz.sh obj.
#include "core/error.h"
#include "touch_scene.h"
#include "scene/obj_scene.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string dir = [] {
        std::filesystem::path d = std::filesystem::temp_directory_path() / "phonglab-fuzz-obj";
        std::filesystem::create_directories(d);
        std::ofstream(d / "a.mtl") << "newmtl m\nKd 0.5 0.5 0.5\nKs 1 1 1\nNs 20\nKe 0 0 0\n";
        return std::filesystem::canonical(d).string();
    }();
    try {
        pl::Scene scene = pl::loadObj("fuzz.obj", std::vector<unsigned char>(data, data + size), dir, dir);
        touchScene(scene);
    } catch (const pl::Error&) {
    }
    return 0;
}
