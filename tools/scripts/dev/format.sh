#!/usr/bin/env bash
# Formats the C++ sources with the committed .clang-format; --check only reports (exit 1 when a file would change).
set -euo pipefail
cd "$(dirname "$0")/../../.."
files=$(git ls-files 'engine/*.cpp' 'engine/*.h' 'tools/*.cpp' 'tools/*.h' 'tests/*.cpp' 'tests/*.h')
if [[ ${1:-} == --check ]]; then
  clang-format --dry-run -Werror $files
else
  clang-format -i $files
fi
