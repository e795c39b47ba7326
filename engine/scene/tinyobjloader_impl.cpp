// tinyobjloader's implementation, compiled here (not linked from Debian's library) so that the sanitizer and
// fuzzer builds instrument it, as engine/scene/tinygltf_impl.cpp does for glTF.
#define TINYOBJLOADER_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <tiny_obj_loader.h>
#pragma GCC diagnostic pop
