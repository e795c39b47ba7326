#!/usr/bin/env bash
# Installs whatever phonglab needs from Debian 12 packages, and nothing when all is present (about a second).
# Safe to run again and again. Uses sudo when not root.
set -euo pipefail

packages=(
  # build (ccache: the test command's second build, and every build after the first, reuse objects)
  cmake ninja-build g++ pkg-config python3 ccache
  # Vulkan: loader and headers, lavapipe (Mesa's CPU driver), the Khronos validation layer
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
  # shaders: glslang as a library, plus the command-line tools the tests use
  glslang-dev glslang-tools spirv-tools
  # libraries
  libglfw3-dev libglm-dev libtinygltf-dev libtinyobjloader-dev nlohmann-json3-dev libstb-dev libimgui-dev libgtest-dev
  # PNG's deflate: zlib, several times faster than stb_image_write's own
  zlib1g-dev
  # labels on images
  fonts-dejavu-core
  # window tests: a virtual X server and real key events
  xvfb xdotool
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ $status == "install ok installed" ]] || missing+=("$p")
done
((${#missing[@]} == 0)) && exit 0

echo "phonglab setup: installing ${missing[*]}" >&2
sudo=()
((EUID == 0)) || sudo=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
