#!/usr/bin/env bash
# The main job: installs what is missing, builds, and renders the lab's scene headless to a PNG.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release >/dev/null
mkdir -p out
build/release/phonglab render scenes/lab08.gltf --out out/lab08.png
