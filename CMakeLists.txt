cmake_minimum_required(VERSION 3.25)
project(phonglab LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(PHONGLAB_WERROR "Treat warnings as errors" OFF)
option(PHONGLAB_TESTS "Build the tests" ON)
option(PHONGLAB_FUZZ "Build the libFuzzer target for the scene loader (clang)" OFF)
set(PHONGLAB_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
if(PHONGLAB_SANITIZE)
  # vptr checks need RTTI, which Debian's glslang is built without.
  add_compile_options(-fsanitize=${PHONGLAB_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all
                      -fno-sanitize=vptr)
  add_link_options(-fsanitize=${PHONGLAB_SANITIZE})
endif()

# ccache where present (tools/setup.sh installs it): tools/test.sh builds two presets from a fresh clone, and
# with CCACHE_BASEDIR set to the clone, a second clone reuses the first one's objects (docs/testing.md).
find_program(PHONGLAB_CCACHE ccache)
if(PHONGLAB_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${PHONGLAB_CCACHE})
endif()

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_package(glslang CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(glfw3 CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

function(phonglab_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wno-missing-field-initializers
    # GCC 12 reports false -Wrestrict positives inside std::string at -O3 (GCC bug 105329).
    -Wno-restrict)
  if(PHONGLAB_SANITIZE)
    # At -O1 the sanitizers' instrumentation gives GCC 12 false maybe-uninitialized reports inside
    # libstdc++'s std::regex and std::function.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(PHONGLAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# --- shader compiler: the one GLSL -> SPIR-V path, used at build time and for hot reload -----------------------
add_library(phonglab_shaderc STATIC engine/shaderc/shader_compiler.cpp engine/shaderc/shader_variants.cpp engine/shaderc/spirv_specialize.cpp engine/core/shading.cpp)
target_include_directories(phonglab_shaderc PUBLIC engine)
target_link_libraries(phonglab_shaderc PUBLIC glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits glm::glm)
phonglab_warnings(phonglab_shaderc)

add_executable(phonglab-shaderc tools/shaderc/phonglab_shaderc.cpp)
target_link_libraries(phonglab-shaderc PRIVATE phonglab_shaderc)
phonglab_warnings(phonglab-shaderc)

file(GLOB PHONGLAB_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*)
set(PHONGLAB_SPV_DIR ${CMAKE_BINARY_DIR}/spv)
set(PHONGLAB_EMBEDDED_SPIRV ${CMAKE_BINARY_DIR}/generated/embedded_spirv.cpp)
add_custom_command(
  OUTPUT ${PHONGLAB_EMBEDDED_SPIRV}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PHONGLAB_SPV_DIR} ${CMAKE_BINARY_DIR}/generated
  COMMAND phonglab-shaderc ${CMAKE_SOURCE_DIR}/shaders ${PHONGLAB_SPV_DIR} ${PHONGLAB_EMBEDDED_SPIRV}
  DEPENDS phonglab-shaderc ${PHONGLAB_SHADER_SOURCES}
  COMMENT "Compiling shaders to SPIR-V with glslang")

# --- the parsers: images, and the scene loaders ------------------------------------------------------------------
# Two lists, each compiled once into its object library: the engine is made of them, the fuzz targets
# (PHONGLAB_FUZZ, below) compile the same lists with the fuzzer's instrumentation, and the replay builds of the
# fuzz entry points (tests/CMakeLists.txt) link them alone, so a list that misses a file fails the ci build.
set(PHONGLAB_IMAGE_SOURCES engine/core/image.cpp engine/core/untrusted_file.cpp engine/core/untrusted_text.cpp
                           engine/core/output_files.cpp)
set(PHONGLAB_LOADER_SOURCES engine/scene/derived_textures.cpp engine/scene/gltf_scene.cpp engine/scene/gltf_source.cpp
                            engine/scene/load_scene.cpp engine/scene/obj_scene.cpp engine/scene/scene.cpp
                            engine/scene/scene_defaults.cpp engine/scene/scene_textures.cpp engine/scene/texture.cpp
                            engine/scene/tinygltf_impl.cpp engine/scene/tinyobjloader_impl.cpp)
# Every file that includes tiny_gltf.h must see the same configuration (engine/scene/tinygltf_impl.cpp says why).
set(PHONGLAB_TINYGLTF_DEFINITIONS TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE)
add_library(phonglab_image_io OBJECT ${PHONGLAB_IMAGE_SOURCES})
add_library(phonglab_loader OBJECT ${PHONGLAB_LOADER_SOURCES})
foreach(target phonglab_image_io phonglab_loader)
  target_include_directories(${target} PUBLIC engine)
  target_compile_definitions(${target} PUBLIC ${PHONGLAB_TINYGLTF_DEFINITIONS})
  target_link_libraries(${target} PUBLIC glm::glm)
  phonglab_warnings(${target})
endforeach()
target_link_libraries(phonglab_image_io PRIVATE ZLIB::ZLIB)
target_link_libraries(phonglab_loader PUBLIC phonglab_image_io)

# --- the engine library ------------------------------------------------------------------------------------------
add_library(phonglab_engine STATIC
  # core/: errors, images, text, output files, untrusted files (images and untrusted files: phonglab_image_io)
  engine/core/exposure.cpp
  engine/core/text.cpp
  # vulkan/: device, resources, swapchain, pipeline state
  engine/vulkan/gpu_timer.cpp
  engine/vulkan/graphics_pipeline.cpp
  engine/vulkan/sanitizer_support.cpp
  engine/vulkan/vk_context.cpp
  engine/vulkan/vk_resources.cpp
  engine/vulkan/vk_swapchain.cpp
  # scene/: the scene and its loaders are phonglab_loader's, below
  # render/: the GPU renderer
  engine/render/camera_matrices.cpp
  engine/render/compare.cpp
  engine/render/effects.cpp
  engine/render/gpu_textures.cpp
  engine/render/pipelines.cpp
  engine/render/renderer.cpp
  engine/render/specialized_spirv.cpp
  engine/render/targets.cpp
  # reference/: the CPU oracle
  engine/reference/bvh.cpp
  engine/reference/formula.cpp
  engine/reference/pixel_report.cpp
  engine/reference/reference.cpp
  engine/reference/tracer.cpp
  # lab/: lab-shader compiling, running and grading
  engine/lab/lab_folder.cpp
  engine/lab/lab_grade.cpp
  engine/lab/lab_infer.cpp
  engine/lab/lab_program.cpp
  engine/lab/lab_reference.cpp
  engine/lab/lab_renderer.cpp
  engine/lab/lab_uniforms.cpp
  ${PHONGLAB_EMBEDDED_SPIRV})
target_include_directories(phonglab_engine PUBLIC engine)
target_link_libraries(phonglab_engine PUBLIC phonglab_loader phonglab_image_io phonglab_shaderc Vulkan::Vulkan glm::glm)
if(PHONGLAB_SANITIZE)
  # The double-precision references and texture sampling, optimized in the sanitizer build (still
  # instrumented), and the images' encoders: at -O0 they took the grader's test from 35 s to over 6 minutes.
  set_source_files_properties(engine/reference/bvh.cpp engine/reference/formula.cpp engine/reference/tracer.cpp engine/lab/lab_reference.cpp engine/lab/lab_grade.cpp engine/scene/texture.cpp
                              engine/core/image.cpp
                              PROPERTIES COMPILE_OPTIONS -O1)
endif()
phonglab_warnings(phonglab_engine)

# The phonglab program (docs/architecture.md): main over cli/ (the options and each command's parser), over
# commands/ (one folder per command whose body is more than a call into engine/) and viewer/, over support/.
add_executable(phonglab tools/phonglab/main.cpp
  tools/phonglab/cli/options.cpp tools/phonglab/cli/frame_commands.cpp tools/phonglab/cli/inspect_commands.cpp
  tools/phonglab/cli/view_command.cpp tools/phonglab/cli/lab_commands.cpp tools/phonglab/cli/bench_command.cpp
  tools/phonglab/viewer/input.cpp tools/phonglab/viewer/window.cpp tools/phonglab/viewer/overlay.cpp
  tools/phonglab/viewer/pin.cpp tools/phonglab/viewer/frame.cpp tools/phonglab/viewer/viewer.cpp
  tools/phonglab/commands/bench/bench.cpp tools/phonglab/commands/bench/bench_plot.cpp
  tools/phonglab/commands/grade/grade.cpp tools/phonglab/commands/grade/grade_results.cpp
  tools/phonglab/support/data_paths.cpp)
target_link_libraries(phonglab PRIVATE phonglab_engine glfw PkgConfig::IMGUI)
target_include_directories(phonglab PRIVATE /usr/include/imgui/backends tools/phonglab)
# On this one file: the others then compile alike in every clone (ccache).
set_source_files_properties(tools/phonglab/support/data_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "PHONGLAB_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";PHONGLAB_BUILD_DIR=\"${CMAKE_BINARY_DIR}\";PHONGLAB_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
phonglab_warnings(phonglab)

# The minimal hand-written Vulkan program that phonglab bench compares its frame time with.
add_executable(phonglab-raw tools/raw/raw_vulkan.cpp engine/vulkan/sanitizer_support.cpp)
target_link_libraries(phonglab-raw PRIVATE phonglab_shaderc Vulkan::Vulkan)
target_compile_definitions(phonglab-raw PRIVATE PHONGLAB_RAW_SHADER_DIR="${CMAKE_SOURCE_DIR}/tools/raw")
phonglab_warnings(phonglab-raw)
add_dependencies(phonglab phonglab-raw)

# cmake --install BUILD --prefix DIR: DIR/bin/phonglab and phonglab-raw, and in DIR/share/phonglab the files
# they read (tools/phonglab/support/data_paths.h): the lab's scenes, the shader sources (F5 and the lab solution), the raw
# program's shaders.
include(GNUInstallDirs)
install(TARGETS phonglab phonglab-raw RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/phonglab/shaders)
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/phonglab/scenes)
install(FILES tools/raw/raw.vert tools/raw/raw.frag DESTINATION ${CMAKE_INSTALL_DATADIR}/phonglab/raw)

if(PHONGLAB_FUZZ)
  # The parsers alone, instrumented: phonglab's loaders and tinygltf's own implementation (engine/scene/tinygltf_impl.cpp)
  # are compiled into each target with the fuzzer's coverage, so the fuzzer sees inside the JSON and glTF parser.
  set(PHONGLAB_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  function(phonglab_fuzz_target name)
    add_executable(${name} ${ARGN})
    target_include_directories(${name} PRIVATE engine)
    target_link_libraries(${name} PRIVATE glm::glm ZLIB::ZLIB)
    target_compile_definitions(${name} PRIVATE ${PHONGLAB_TINYGLTF_DEFINITIONS})
    target_compile_options(${name} PRIVATE ${PHONGLAB_FUZZ_FLAGS})
    target_link_options(${name} PRIVATE ${PHONGLAB_FUZZ_FLAGS})
  endfunction()
  # The lists are the ones the replay builds link alone in every ci and asan build (tests/CMakeLists.txt).
  phonglab_fuzz_target(phonglab_fuzz_scene tests/fuzz/scene_loader.cpp ${PHONGLAB_LOADER_SOURCES} ${PHONGLAB_IMAGE_SOURCES})
  phonglab_fuzz_target(phonglab_fuzz_obj tests/fuzz/obj_loader.cpp ${PHONGLAB_LOADER_SOURCES} ${PHONGLAB_IMAGE_SOURCES})
  phonglab_fuzz_target(phonglab_fuzz_image tests/fuzz/image_reader.cpp ${PHONGLAB_IMAGE_SOURCES})
endif()

if(PHONGLAB_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
