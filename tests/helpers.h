#pragma once
// Shared by the tests: paths, temporary files, and running the phonglab command as a user would.
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <sys/wait.h>

namespace test {

// The GPU against the reference, in linear float, on pixels both cover with the same triangle
// (docs/testing.md): the one tolerance every GPU test starts from.
constexpr double kGpuTolerance = 2e-3;

// Under CI (CI set), which has ../shared and lavapipe and expects every test to run, a test that would skip
// fails instead, as real_models does (docs/testing.md); elsewhere it is ctest's "Skipped", never a pass.
inline bool underCi() {
    const char* ci = std::getenv("CI");
    return ci && *ci;
}
#define PL_SKIP_UNLESS_CI(why)                                                                               \
    do {                                                                                                     \
        if (test::underCi()) {                                                                               \
            GTEST_FAIL() << "would skip, and CI (CI is set) expects it to run: " << why;                     \
        } else {                                                                                             \
            GTEST_SKIP() << why;                                                                             \
        }                                                                                                    \
    } while (0)

// Every scene in scenes/, as tools/scripts/dev/make_scenes.py writes them.
inline const std::vector<std::string> kScenes = {"lab08",    "multilight",    "materials",
                                                 "triangle", "interpolation", "lights256",
                                                 "textured", "textured_floor"};

// Every scene in scenes/hard/, one numerical hazard each.
inline const std::vector<std::string> kHardScenes = {"256_lights_summed",       "back_faces",
                                                     "degenerate_geometry",     "grazing_view",
                                                     "half_vector_zero",        "intensity_1e6",
                                                     "intensity_1e_8",          "lab08_offset_1e5",
                                                     "lab08_offset_1e6",        "light_1e4_above_surface",
                                                     "light_behind_surface",    "light_on_surface",
                                                     "mirrored_scale",          "near_1e_4_far_1e6",
                                                     "nonuniform_scale",        "shininess",
                                                     "spot_cutoff_0_5deg",      "spot_cutoff_90deg",
                                                     "spot_inner_equals_outer", "spot_unnormalized_direction",
                                                     "subpixel_triangles",      "lamp_in_floor",
                                                     "spot_in_floor",           "light_in_tilted_plane"};

// Both, as paths under scenes/ without the extension ("lab08", "hard/shininess", ...).
inline std::vector<std::string> allScenes() {
    std::vector<std::string> out(kScenes.begin(), kScenes.end());
    for (const std::string& h : kHardScenes)
        out.push_back("hard/" + h);
    return out;
}

// A scene path as a test name: letters, digits and underscores only.
inline std::string testName(std::string s) {
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return s;
}

// Where the build put things, defined in tests/paths.cpp alone: the other test files then compile the same in
// every clone, which lets ccache reuse them (docs/testing.md, "The test cycle").
extern const char* const kSourceDir;
extern const char* const kPhonglabExe; // "" in the unit tests
extern const char* const kPhonglabRawExe;

inline std::string sourcePath(const std::string& relative) {
    return std::string(kSourceDir) + "/" + relative;
}

// A fresh folder per test under the system temp dir.
inline std::filesystem::path tempDir(const std::string& name) {
    auto dir = std::filesystem::temp_directory_path() / ("phonglab-test-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline void writeFile(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

inline std::string readFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

struct RunResult {
    int status = -1;
    std::string out, err;
};

// Runs `phonglab ARGS` through the shell; stdout and stderr are captured to files beside it.
inline RunResult runPhonglab(const std::string& args, const std::filesystem::path& dir) {
    auto outPath = dir / "stdout.txt", errPath = dir / "stderr.txt";
    std::string cmd = std::string("'") + kPhonglabExe + "' " + args + " >'" + outPath.string() + "' 2>'" +
                      errPath.string() + "'";
    int raw = std::system(cmd.c_str());
    RunResult r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = readFile(outPath);
    r.err = readFile(errPath);
    return r;
}

} // namespace test
