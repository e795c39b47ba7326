#pragma once
// Where phonglab finds its own files: the lab's scenes, the shader sources F5 reloads and the lab solution
// `grade` compares against. An installed phonglab (`cmake --install`) finds them in PREFIX/share/phonglab
// beside its PREFIX/bin, and only there; one run from its build folder, in the source tree it was built from.
#include <string>

namespace pl {

// "scenes/lab08.gltf", "shaders": the path of one of phonglab's own files or folders. An installed phonglab
// whose PREFIX/share/phonglab is missing, not a folder or unreadable throws pl::Error naming it.
std::string dataPath(const std::string& relative);

// The CMake build type phonglab was built with ("Release", "Debug"), for the bench's report.
const char* buildType();

} // namespace pl
