#!/usr/bin/env bash
# Regenerates the images in docs/images/ with the phonglab command itself (run after building).
set -euo pipefail
cd "$(dirname "$0")/../../.."
exe=${PHONGLAB:-build/release/phonglab}
out=docs/images
mkdir -p "$out"
"$exe" render scenes/lab08.gltf --size 640x360 --out "$out/lab08.png" --validation
"$exe" render scenes/lab08.gltf --size 640x360 --toggle-spot --out "$out/lab08-spot.png" --validation
"$exe" render scenes/materials.gltf --size 640x360 --out "$out/materials.png" --validation
"$exe" render scenes/multilight.gltf --size 640x360 --out "$out/multilight.png" --validation
"$exe" render scenes/triangle.gltf --size 360x360 --out "$out/triangle.png" --validation
"$exe" render scenes/textured.gltf --size 640x360 --out "$out/textured.png" --validation
for scene in interpolation lab08; do
  "$exe" compare "scenes/$scene.gltf" --size 400x300 --out "$out/compare-$scene.png" --validation
  "$exe" compare "scenes/$scene.gltf" --size 400x300 --lighting vertex --out "$out/compare-$scene-vertex.png" --validation
done
"$exe" render scenes/lab08.gltf --size 640x360 --lighting vertex --out "$out/lab08-gouraud.png" --validation
# docs/lab-shaders.md: a graded report of a solution with a known mistake (the cone test inverted), state
# "spot on": the solution's frame, the reference and where they differ.
lab=$(mktemp -d)
python3 tests/lab_solutions.py . "$lab" >/dev/null
(cd "$lab" && "$(realpath -m "$OLDPWD/$exe")" grade cone-inverted --out report --validation) \
  >"$out/grade-cone-inverted.txt" || true
for part in solution reference heat; do
  cp "$lab/report/02-spot-on-$part.png" "$out/grade-spot-on-$part.png"
done
rm -rf "$lab"
# docs/scenes.md: Khronos' KHR_texture_transform conformance model, every arrow on its green marker.
if [[ -f ../shared/real-models/TextureTransformTest/TextureTransformTest.gltf ]]; then
  "$exe" render ../shared/real-models/TextureTransformTest/TextureTransformTest.gltf --size 640x360 --srgb \
    --out "$out/texture-transform-test.png" --validation
fi
