#!/usr/bin/env bash
# Fuzzes one of phonglab's parsers with libFuzzer (clang from Debian), seeded with the repository's scenes and
# hostile inputs, tests/fuzz/corpus/ and, when present, the models in ../shared/. Crashers land in
# build/fuzz/findings-TARGET/. ctest's fuzz_replay_* replay the same seeds through a gcc build of each target.
# Usage: tools/scripts/dev/fuzz.sh scene|obj|image [SECONDS] (default 600). Needs: apt-get install clang.
set -euo pipefail
cd "$(dirname "$0")/../../.."
target=${1:?usage: tools/scripts/dev/fuzz.sh scene|obj|image [SECONDS]}
seconds=${2:-600}
command -v clang++ >/dev/null || { echo "tools/scripts/dev/fuzz.sh: clang++ is missing (apt-get install clang)" >&2; exit 1; }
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
  cp -n tests/fuzz/corpus/*.obj "$corpus/"
  options+=(-max_len=100000)
  ;;
image)
  find docs/images -name '*.png' -size -200k -exec cp -n {} "$corpus/" \; 2>/dev/null || true
  [[ -d ../shared/real-models ]] && find ../shared/real-models \( -name '*.jpg' -o -name '*.png' \) -size -200k -exec cp -n {} "$corpus/" \;
  cp -n tests/fuzz/corpus/*.pfm "$corpus/"
  options+=(-max_len=100000)
  ;;
*) echo "tools/scripts/dev/fuzz.sh: unknown target '$target' (scene, obj or image)" >&2; exit 2 ;;
esac
build/fuzz/phonglab_fuzz_$target "$corpus" "${options[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -artifact_prefix="$findings/" -print_final_stats=1
