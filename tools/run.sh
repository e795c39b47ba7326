#!/usr/bin/env bash
# The main job: installs what is missing, builds, and renders the lab's scene headless to PNGs: the lab's spot
# state, then the frame a newcomer should see first, the lab's point light on the sphere.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release >/dev/null
mkdir -p out
build/release/phonglab render scenes/lab08.gltf --toggle-spot --out out/lab08-spot.png
build/release/phonglab render scenes/lab08.gltf --out out/lab08.png
# With a display, open the same scene in the viewer (F: the spot; Esc quits).
if [[ -n ${DISPLAY:-}${WAYLAND_DISPLAY:-} ]]; then
  build/release/phonglab view scenes/lab08.gltf
fi
