#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds (warnings are errors), runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j "$(nproc)"
