// tinygltf's implementation, compiled here rather than linked from Debian's prebuilt library, so that the
// sanitizer and fuzzer builds instrument the parser too, and so that it is built without the parts phonglab
// does not want it to have: it never decodes images (stb_image is not compiled in) and never opens an image
// file itself (phonglab resolves every external file, docs/security.md).
// The build defines TINYGLTF_NO_STB_IMAGE, TINYGLTF_NO_STB_IMAGE_WRITE and TINYGLTF_NO_EXTERNAL_IMAGE for
// every file that includes the header (CMakeLists.txt), since its inline parts differ with them.
#define TINYGLTF_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <tiny_gltf.h>
#pragma GCC diagnostic pop
