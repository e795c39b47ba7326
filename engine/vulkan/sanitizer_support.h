#pragma once
// AddressSanitizer builds (the asan preset) and the Vulkan driver: docs/testing.md, "Sanitizers".

namespace pl {

// In an ASan build, keeps the Vulkan loader, driver and layers that are loaded now resident until the process
// ends, so that LeakSanitizer can name them in its stacks and the suppressions of sanitizer_support.cpp can
// tell their allocations from phonglab's. Does nothing in other builds.
void keepDriverResident();

} // namespace pl
