#include "vulkan/sanitizer_support.h"

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>

#include <cstring>
#include <string>
#include <vector>

// The driver's own allocations that it never frees (lavapipe's LLVM JIT registers its frames for good, and
// the loader keeps a few tables): not phonglab's to fix, and left out of LeakSanitizer's report by module.
// The modules must still be loaded at exit for their names to appear, which keepDriverResident sees to.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libvulkan_lvp\n"
           "leak:libLLVM\n"
           "leak:libVkLayer_khronos_validation\n"
           "leak:libvulkan.so\n";
}

namespace pl {

void keepDriverResident() {
    std::vector<std::string> drivers;
    dl_iterate_phdr(
        [](dl_phdr_info* info, size_t, void* out) {
            const char* name = info->dlpi_name;
            if (name &&
                (std::strstr(name, "vulkan") || std::strstr(name, "LLVM") || std::strstr(name, "VkLayer")))
                static_cast<std::vector<std::string>*>(out)->push_back(name);
            return 0;
        },
        &drivers);
    for (const std::string& path : drivers)
        dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE); // a reference never released
}

} // namespace pl
#else
namespace pl {
void keepDriverResident() {}
} // namespace pl
#endif
