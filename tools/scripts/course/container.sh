#!/usr/bin/env bash
# Builds the grading image from Containerfile with podman or docker, whichever can build here; says so in one
# line where neither can. Usage: tools/scripts/course/container.sh [TAG]   (default phonglab:latest)
set -euo pipefail
cd "$(dirname "$0")/../../.."
tag=${1:-phonglab:latest}
for engine in podman docker; do
  # A client alone is not enough: `info` answers only where an engine runs.
  if command -v "$engine" >/dev/null 2>&1 && "$engine" info >/dev/null 2>&1; then
    "$engine" build -f Containerfile -t "$tag" .
    echo "phonglab: built $tag with $engine ($("$engine" image inspect "$tag" --format '{{.Size}}') bytes)"
    exit 0
  fi
done
echo "phonglab: tools/scripts/course/container.sh: neither podman nor docker can build images here (install one, with its engine running)" >&2
exit 1
