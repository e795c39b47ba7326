#!/usr/bin/env bash
# The main job: installs what is missing, builds, and renders the lab's scene headless to a PNG.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release >/dev/null
mkdir -p out
build/release/phonglab render scenes/lab08.gltf --out out/lab08.png
# With a display, open the same scene in the viewer (Esc quits).
if [[ -n ${DISPLAY:-}${WAYLAND_DISPLAY:-} ]]; then
  build/release/phonglab view scenes/lab08.gltf
fi
