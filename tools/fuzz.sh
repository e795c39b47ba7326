#!/usr/bin/env bash
# Fuzzes the scene loader with libFuzzer (clang from Debian), seeded with scenes/ and, when present,
# ../shared/gltf-samples/. Usage: tools/fuzz.sh [SECONDS] (default 600). Needs: apt-get install clang.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
command -v clang++ >/dev/null || { echo "tools/fuzz.sh: clang++ is missing (apt-get install clang)" >&2; exit 1; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
corpus=build/fuzz/corpus
mkdir -p "$corpus"
seeds=(scenes scenes/hard)
[[ -d ../shared/gltf-samples ]] && seeds+=(../shared/gltf-samples)
find "${seeds[@]}" -name '*.gltf' -size -600k -exec cp -n {} "$corpus/" \; 2>/dev/null || true
build/fuzz/phonglab_fuzz_scene "$corpus" -max_total_time="$seconds" -max_len=1000000 -rss_limit_mb=4096 \
  -print_final_stats=1
