#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds (warnings are errors), runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
# Object files are shared between clones: paths relative to the clone, the working folder not hashed.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j "$(nproc)"
# Again under AddressSanitizer and UndefinedBehaviorSanitizer: every test of host code, and of each GPU matrix
# one combination per scene (docs/testing.md, "Under ASan"); the Vulkan driver's own leaks are told apart
# (engine/vulkan/sanitizer_support.cpp). Not the window test, whose timing ASan slows.
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan -j "$(nproc)"
