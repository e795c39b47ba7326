#include "support/data_paths.h"

#include "core/error.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>

namespace pl {

std::string dataPath(const std::string& relative) {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::canonical("/proc/self/exe", ec);
    if (ec)
        throw Error("/proc/self/exe: cannot be resolved (" + ec.message() +
                    "); phonglab cannot find its own files");
    // Run from its build folder (or a folder in it): the source tree it was built from.
    const std::filesystem::path build = std::filesystem::weakly_canonical(PHONGLAB_BUILD_DIR, ec);
    if (!ec) {
        if (std::mismatch(build.begin(), build.end(), exe.begin(), exe.end()).first == build.end())
            return std::string(PHONGLAB_SOURCE_DIR) + "/" + relative;
    }
    // Installed: PREFIX/share/phonglab beside PREFIX/bin, and only there (docs/security.md).
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "phonglab";
    const std::filesystem::file_status st = std::filesystem::status(installed, ec);
    const char* problem = !std::filesystem::exists(st)                    ? "does not exist"
                          : !std::filesystem::is_directory(st)            ? "is not a folder"
                          : ::access(installed.c_str(), R_OK | X_OK) != 0 ? "cannot be read"
                                                                          : nullptr;
    if (problem)
        throw Error(installed.string() + ": " + problem +
                    "; an installed phonglab reads its own files from there only (install it again)");
    return (installed / relative).string();
}

const char* buildType() {
    return PHONGLAB_BUILD_TYPE;
}

} // namespace pl
