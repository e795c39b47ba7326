#!/usr/bin/env bash
# The long run of the hazard search (tests/test_search.cpp): random scenes near the numerical hazards, every
# variant against the reference. Usage: tools/scripts/dev/search.sh [FIRST [COUNT]] (default 1 1000). Prints each failing
# seed and variant, then how many seeds it covered and how many failed. Run after building the ci preset.
set -euo pipefail
cd "$(dirname "$0")/../../.."
first=${1:-1}
count=${2:-1000}
exe=${PHONGLAB_GPU_TESTS:-build/ci/tests/phonglab_gpu_tests}
PHONGLAB_SEARCH_SEEDS="$first:$count" "$exe" --gtest_filter='Search.*' --gtest_brief=1 2>&1 |
  grep -E '^search:|seed [0-9]+ ' || true
