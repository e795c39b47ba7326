#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds (warnings are errors), runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j "$(nproc)"
# The loader, images, reference math and the command line's rejection paths again under AddressSanitizer and
# UndefinedBehaviorSanitizer (Vulkan's driver and loader are not instrumented, so the GPU tests stay out).
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan -j "$(nproc)"
