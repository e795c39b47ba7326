#!/usr/bin/env bash
# Fuzzes one of phonglab's parsers with libFuzzer (clang from Debian), seeded with the repository's scenes and
# hostile inputs and, when present, the models in ../shared/. Crashers land in build/fuzz/findings-TARGET/.
# Usage: tools/fuzz.sh scene|obj|image [SECONDS] (default 600). Needs: apt-get install clang.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: tools/fuzz.sh scene|obj|image [SECONDS]}
seconds=${2:-600}
command -v clang++ >/dev/null || { echo "tools/fuzz.sh: clang++ is missing (apt-get install clang)" >&2; exit 1; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
corpus=build/fuzz/corpus-$target
findings=build/fuzz/findings-$target
mkdir -p "$corpus" "$findings"
options=()
case $target in
scene)
  seeds=(scenes tests/hostile)
  [[ -d ../shared ]] && seeds+=(../shared/gltf-samples ../shared/real-models)
  find "${seeds[@]}" \( -name '*.gltf' -o -name '*.glb' \) -size -600k -exec cp -n {} "$corpus/" \; 2>/dev/null || true
  options+=(-dict=tests/fuzz/gltf.dict -max_len=600000)
  ;;
obj)
  find tests/hostile -name '*.obj' -exec cp -n {} "$corpus/" \; 2>/dev/null || true
  [[ -d ../shared/real-models ]] && find ../shared/real-models -name '*.obj' -size -100k -exec cp -n {} "$corpus/" \;
  printf 'mtllib a.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n' >"$corpus/seed.obj"
  options+=(-max_len=100000)
  ;;
image)
  find docs/images -name '*.png' -size -200k -exec cp -n {} "$corpus/" \; 2>/dev/null || true
  [[ -d ../shared/real-models ]] && find ../shared/real-models \( -name '*.jpg' -o -name '*.png' \) -size -200k -exec cp -n {} "$corpus/" \;
  printf 'PF\n2 1\n-1.0\n%024d' 0 >"$corpus/tiny.pfm"
  printf 'Pf\n1 1\n-1.0\n%04d' 0 >"$corpus/gray.pfm"
  options+=(-max_len=100000)
  ;;
*) echo "tools/fuzz.sh: unknown target '$target' (scene, obj or image)" >&2; exit 2 ;;
esac
build/fuzz/phonglab_fuzz_$target "$corpus" "${options[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -artifact_prefix="$findings/" -print_final_stats=1
