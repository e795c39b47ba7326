# The grading image (docs/ci/README.md): phonglab installed over Debian 12 with lavapipe, Mesa's Vulkan driver
# on the CPU, so that a course's CI runners grade without a GPU. Two stages: the build, then a runtime image
# with the installed program and the libraries it loads, nothing else. Build it with tools/scripts/course/container.sh.
FROM debian:bookworm AS build
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends cmake ninja-build g++ pkg-config python3 \
      libvulkan-dev glslang-dev spirv-tools libglfw3-dev libglm-dev libtinygltf-dev libtinyobjloader-dev \
      nlohmann-json3-dev libstb-dev libimgui-dev zlib1g-dev \
 && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPHONGLAB_TESTS=OFF \
 && cmake --build /build \
 && cmake --install /build --prefix /opt/phonglab

FROM debian:bookworm-slim
# The shared libraries phonglab links (ldd), lavapipe, and the font its labels use.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends libvulkan1 mesa-vulkan-drivers libglfw3 libstb0 zlib1g \
      fonts-dejavu-core \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/phonglab /opt/phonglab
ENV PATH=/opt/phonglab/bin:$PATH
# No entrypoint: CI systems run their own shell in the image (GitHub's container jobs, GitLab's script).
CMD ["phonglab", "--help"]
