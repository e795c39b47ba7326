#include "lab/lab_folder.h"

#include "lab/lab_program.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

namespace pl {
namespace {

namespace fs = std::filesystem;

// The frameworks' own places for lab 08's shaders.
constexpr const char* kLayouts[] = {"src/lab_m1/lab8/shaders", "Source/Laboratoare/Laborator8/Shaders"};
// A walk of a handed-in tree stops past these: a repository is a few thousand entries.
constexpr int kMaxDepth = 10;
constexpr size_t kMaxEntries = 100000;

bool isRegular(const fs::path& p) {
    std::error_code ec;
    return fs::symlink_status(p, ec).type() == fs::file_type::regular;
}

// `relative` under `dir` through real folders only: a link on the way may lead out of what was handed in.
bool realFolderPath(const fs::path& dir, const fs::path& relative) {
    fs::path at = dir;
    for (const fs::path& part : relative) {
        at /= part;
        std::error_code ec;
        if (fs::symlink_status(at, ec).type() != fs::file_type::directory) return false;
    }
    return true;
}

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool namesLab8(const std::string& path) {
    const std::string p = lower(path);
    return p.find("lab8") != std::string::npos || p.find("lab08") != std::string::npos ||
           p.find("laborator8") != std::string::npos || p.find("lab_8") != std::string::npos;
}

} // namespace

LabSubmission findLabShaders(const std::string& dir) {
    LabSubmission s;
    s.dir = s.shaders = dir;
    auto found = [&](const fs::path& folder) {
        s.shaders = folder.string();
        s.bonus = isRegular(folder / kLabBonusFragmentFile);
        return s;
    };
    std::error_code ec;
    if (fs::symlink_status(dir, ec).type() != fs::file_type::directory) return s;
    if (fs::exists(fs::symlink_status(fs::path(dir) / kLabVertexFile, ec))) return found(dir);
    for (const char* layout : kLayouts)
        if (realFolderPath(dir, layout) && isRegular(fs::path(dir) / layout / kLabVertexFile))
            return found(fs::path(dir) / layout);
    // Any other folder named for lab 8 that holds the vertex shader; the shortest path where there are more.
    std::vector<fs::path> candidates;
    size_t entries = 0;
    fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
    for (; !ec && it != end && entries < kMaxEntries; it.increment(ec), ++entries) {
        if (it.depth() >= kMaxDepth) it.disable_recursion_pending();
        if (it->symlink_status(ec).type() != fs::file_type::regular ||
            it->path().filename() != kLabVertexFile)
            continue;
        const fs::path folder = it->path().parent_path();
        if (namesLab8(fs::relative(folder, dir, ec).string())) candidates.push_back(folder);
    }
    if (candidates.empty()) return s;
    std::sort(candidates.begin(), candidates.end(), [](const fs::path& a, const fs::path& b) {
        return a.string().size() != b.string().size() ? a.string().size() < b.string().size() : a < b;
    });
    return found(candidates.front());
}

} // namespace pl
