#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds (warnings are errors), runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
# Object files are shared between clones: paths relative to the clone, the working folder not hashed.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
cmake --preset ci >/dev/null
cmake --build --preset ci
# One more test than cores: each test is a process that waits part of its time (start-up, files), and a third
# keeps both cores busy: the GPU matrices run about 14% faster than with two (docs/testing.md).
jobs=$(($(nproc) + 1))
ctest --preset ci -j "$jobs"
# Again under AddressSanitizer and UndefinedBehaviorSanitizer: every test of host code, and of each GPU matrix
# one combination per scene (docs/testing.md, "Under ASan"); the Vulkan driver's own leaks are told apart
# (engine/vulkan/sanitizer_support.cpp). Not the window test, whose timing ASan slows.
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan -j "$jobs"
