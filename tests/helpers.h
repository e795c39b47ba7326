#pragma once
// Shared by the tests: paths, temporary files, and running the phonglab command as a user would.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <sys/wait.h>

namespace test {

// Every scene in scenes/, as tools/make_scenes.py writes them.
inline const std::vector<const char*> kScenes = {"lab08",    "multilight",    "materials",
                                                 "triangle", "interpolation", "lights256"};

inline std::string sourcePath(const std::string& relative) {
    return std::string(PHONGLAB_SOURCE_DIR) + "/" + relative;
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

#ifdef PHONGLAB_EXE
// Runs `phonglab ARGS` through the shell; stdout and stderr are captured to files beside it.
inline RunResult runPhonglab(const std::string& args, const std::filesystem::path& dir) {
    auto outPath = dir / "stdout.txt", errPath = dir / "stderr.txt";
    std::string cmd = std::string("'") + PHONGLAB_EXE + "' " + args + " >'" + outPath.string() + "' 2>'" +
                      errPath.string() + "'";
    int raw = std::system(cmd.c_str());
    RunResult r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = readFile(outPath);
    r.err = readFile(errPath);
    return r;
}
#endif

} // namespace test
