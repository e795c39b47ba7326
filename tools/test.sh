#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds (warnings are errors), runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j "$(nproc)"
# Every test again under AddressSanitizer and UndefinedBehaviorSanitizer, GPU ones included (the Vulkan driver's
# own leaks are told apart: engine/sanitizer_support.cpp), but for the window test, whose timing ASan slows.
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan -j "$(nproc)"
