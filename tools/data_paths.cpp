#include "data_paths.h"

#include <filesystem>

namespace pl {

std::string dataPath(const std::string& relative) {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::canonical("/proc/self/exe", ec);
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "phonglab";
    if (!ec && std::filesystem::is_directory(installed, ec)) return (installed / relative).string();
    return std::string(PHONGLAB_SOURCE_DIR) + "/" + relative;
}

const char* buildType() {
    return PHONGLAB_BUILD_TYPE;
}

} // namespace pl
