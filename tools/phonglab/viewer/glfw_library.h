#pragma once
// GLFW, loaded when a window opens rather than when phonglab starts (docs/bench.md, "Start-up"): a process
// that never opens a window keeps GLFW and the X11 libraries out of the dynamic linker's global scope, which
// every symbol of the Vulkan driver (LLVM's among them) is looked up through.

namespace pl::view {

// Loads libglfw.so.3 into this process once, before any glfw call; throws naming the library and the
// function that is missing.
void loadGlfw();

} // namespace pl::view
