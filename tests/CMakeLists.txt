find_package(GTest REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)

# Unit tests: no Vulkan device needed.
# The build's paths are defined on paths.cpp alone (tests/helpers.h says why), compiled once per test binary.
add_library(phonglab_unit_test_paths OBJECT paths.cpp)
target_compile_definitions(phonglab_unit_test_paths PRIVATE PHONGLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Each test binary's files compiled as one translation unit (phonglab_unity_source, CMakeLists.txt).
phonglab_unity_source(PHONGLAB_UNIT_TEST_SOURCES phonglab_unit_tests test_layout.cpp test_scene.cpp test_reference.cpp
                      test_image.cpp test_shader_compiler.cpp test_specialized_spirv.cpp test_lab.cpp)
add_executable(phonglab_unit_tests ${PHONGLAB_UNIT_TEST_SOURCES} $<TARGET_OBJECTS:phonglab_unit_test_paths>)
target_link_libraries(phonglab_unit_tests PRIVATE phonglab_engine GTest::gtest_main)
phonglab_warnings(phonglab_unit_tests)

# GPU tests: render on the Vulkan device (lavapipe in CI) with the validation layer on, checked against the
# CPU reference; and the command line as a user runs it.
add_library(phonglab_gpu_test_paths OBJECT paths.cpp)
target_compile_definitions(phonglab_gpu_test_paths PRIVATE PHONGLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                           PHONGLAB_EXE="$<TARGET_FILE:phonglab>"
                                                           PHONGLAB_RAW_EXE="$<TARGET_FILE:phonglab-raw>")
phonglab_unity_source(PHONGLAB_GPU_TEST_SOURCES phonglab_gpu_tests test_gpu.cpp test_variants.cpp test_specialization.cpp
                      test_hard.cpp test_cli.cpp test_merged_draws.cpp test_raw.cpp test_search.cpp)
add_executable(phonglab_gpu_tests ${PHONGLAB_GPU_TEST_SOURCES} $<TARGET_OBJECTS:phonglab_gpu_test_paths>)
target_link_libraries(phonglab_gpu_tests PRIVATE phonglab_engine GTest::gtest_main)
# The programs the tests run are built before the tests are linked, their files compiled alongside.
set_property(TARGET phonglab_gpu_tests APPEND PROPERTY LINK_DEPENDS $<TARGET_FILE:phonglab> $<TARGET_FILE:phonglab-raw>)
phonglab_warnings(phonglab_gpu_tests)

include(GoogleTest)
gtest_discover_tests(phonglab_unit_tests DISCOVERY_TIMEOUT 60)
# The GPU tests: one ctest entry per scene of a parameterized suite, its variants in one process on one device,
# and one per other test (tests/ctest_groups.py, run after each build as gtest_discover_tests would be).
# Under the sanitizers the big matrices run one variant per scene: the same host code, a twelfth of the draws.
set(PHONGLAB_GPU_CTEST ${CMAKE_CURRENT_BINARY_DIR}/phonglab_gpu_tests_groups.cmake)
if(PHONGLAB_SANITIZE)
  set(PHONGLAB_GPU_SUBSET "SpecializedEqualsUber|EveryHardScene|SharedVertices|EveryVariant|LumGate"
      "SpecializedEqualsUber.*_smooth_fragment_blinn$|EveryHardScene.*_flat_vertex_phong$|SharedVertices.*_noperspective_fragment$|EveryVariant.*_noperspective_vertex_phong$|LumGate.*_smooth_fragment_blinn$")
endif()
add_custom_command(TARGET phonglab_gpu_tests POST_BUILD
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/ctest_groups.py $<TARGET_FILE:phonglab_gpu_tests>
          ${PHONGLAB_GPU_CTEST} ${CMAKE_CURRENT_BINARY_DIR} "PHONGLAB_VALIDATION=1;PHONGLAB_DEVICE=$ENV{PHONGLAB_DEVICE}"
          ${PHONGLAB_GPU_SUBSET}
  BYPRODUCTS ${PHONGLAB_GPU_CTEST} VERBATIM)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/phonglab_gpu_tests_include.cmake
  "if(EXISTS \"${PHONGLAB_GPU_CTEST}\")\n  include(\"${PHONGLAB_GPU_CTEST}\")\nelse()\n"
  "  add_test(phonglab_gpu_tests_NOT_BUILT phonglab_gpu_tests_NOT_BUILT)\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/phonglab_gpu_tests_include.cmake)

# The fuzz targets' entry points (tests/fuzz) built with this compiler and a main that replays files through
# them, linked with the parser lists alone (PHONGLAB_IMAGE_SOURCES, PHONGLAB_LOADER_SOURCES): the fuzz preset's
# targets keep linking, and the hostile inputs, the committed scenes and images and the fuzz corpus pass
# through them clean, under ASan and UBSan in the asan build (docs/testing.md, "Fuzzing").
# (An object library's objects reach only what links it directly: the loader's targets name both.)
foreach(target scene_loader:phonglab_loader,phonglab_image_io obj_loader:phonglab_loader,phonglab_image_io
               image_reader:phonglab_image_io)
  string(REPLACE ":" ";" parts ${target})
  list(GET parts 0 source)
  list(GET parts 1 parsers)
  string(REPLACE "," ";" parsers ${parsers})
  string(REGEX REPLACE "_.*" "" target ${source})
  add_executable(phonglab_replay_${target} fuzz/replay_main.cpp fuzz/${source}.cpp)
  target_link_libraries(phonglab_replay_${target} PRIVATE ${parsers})
  phonglab_warnings(phonglab_replay_${target})
  add_test(NAME fuzz_replay_${target} COMMAND phonglab_replay_${target} ${CMAKE_SOURCE_DIR}/tests/hostile
           ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus ${CMAKE_SOURCE_DIR}/scenes ${CMAKE_SOURCE_DIR}/docs/images)
endforeach()

# Every SPIR-V module the build made passes spirv-val for the Vulkan 1.3 environment.
find_program(SPIRV_VAL spirv-val REQUIRED)
add_test(NAME spirv_val COMMAND sh -c
  "n=0; for f in '${PHONGLAB_SPV_DIR}'/*.spv; do '${SPIRV_VAL}' --target-env vulkan1.3 \"$f\" || exit 1; n=$((n+1)); done; echo \"$n modules valid\"; [ $n -ge 72 ]")

# The sanitizer build runs the slowest scripts in their quick mode: fewer cases, the same host paths.
if(PHONGLAB_SANITIZE)
  set(PHONGLAB_QUICK_MODE --quick)
endif()

# Hostile input as a user meets it (tests/test_hostile.py, docs/security.md); the sanitizer build runs the
# load-only part, without the Vulkan driver, which is not instrumented.
if(PHONGLAB_SANITIZE)
  set(PHONGLAB_HOSTILE_MODE --no-gpu)
endif()
add_test(NAME hostile_inputs COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.py
                                     $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR} ${PHONGLAB_HOSTILE_MODE})
set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 600)
add_test(NAME hostile_files_reproducible COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hostile/make_hostile.py --check)

# Models nobody here wrote, from ../shared (skipped when it is absent): framed, shaded, no validation message.
if(NOT PHONGLAB_SANITIZE)
  add_test(NAME real_models COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_real_models.py
                                    $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR})
  set_tests_properties(real_models PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# phonglab grade over phonglab's own lab solution, its interpretations and a copy per known mistake.
add_test(NAME lab_grade COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_grade.py
                                $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR} ${PHONGLAB_QUICK_MODE})
set_tests_properties(lab_grade PROPERTIES TIMEOUT 600)
# grade's JSON and JUnit files, many jobs' results joined, and the CI recipes of docs/ci/ run step by step.
add_test(NAME grade_results COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_grade_results.py
                                    $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR} ${PHONGLAB_QUICK_MODE})
set_tests_properties(grade_results PROPERTIES TIMEOUT 300 ENVIRONMENT "PHONGLAB_VALIDATION=1")
# Students' folders that reach outside, inject into terminals and reports, or exhaust the teacher's machine.
add_test(NAME lab_grade_hostile COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_grade_hostile.py
                                        $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR} ${PHONGLAB_QUICK_MODE})
set_tests_properties(lab_grade_hostile PROPERTIES TIMEOUT 300)

# Textured OBJ/MTL as users write them, against the reference.
add_test(NAME obj_textures COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_obj_textures.py
                                   $<TARGET_FILE:phonglab>)

# An installed phonglab renders, grades and opens the viewer from outside the source tree.
add_test(NAME installed COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py ${CMAKE_BINARY_DIR})
set_tests_properties(installed PROPERTIES TIMEOUT 300)

# phonglab explain: the terms add up to the reference's pixel, gpu is render --float's, cone and lum shown right.
add_test(NAME explain_pixel COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_explain.py
                                    $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR} ${PHONGLAB_QUICK_MODE})
set_tests_properties(explain_pixel PROPERTIES TIMEOUT 300 ENVIRONMENT "PHONGLAB_VALIDATION=1")

# engine/'s folders are its layers: includes point down, no two modules need each other, no function over 120
# lines (docs/architecture.md).
add_test(NAME engine_layers COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_layers.py ${CMAKE_SOURCE_DIR})

# Every entry of tools/scripts/dev/mutate.py still applies exactly once and compiles, and its first tests exist (the full
# mutation run is a script: docs/testing.md, "Mutation runs"). Not under the sanitizers: it builds nothing there.
if(NOT PHONGLAB_SANITIZE)
  add_test(NAME mutations_apply COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/scripts/dev/mutate.py --check
                                        ${CMAKE_BINARY_DIR} $<TARGET_FILE:phonglab-shaderc>)
  # The "counted honestly" table of docs/testing.md is what this build's ctest lists (tools/scripts/dev/test_counts.py).
  add_test(NAME test_counts_current COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/scripts/dev/test_counts.py --check
                                            ${CMAKE_BINARY_DIR})
endif()

# The committed scenes are what the generator writes.
add_test(NAME scenes_reproducible COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/scripts/dev/make_scenes.py --check)

# The viewer in a real window under Xvfb, driven by xdotool key events.
find_program(XVFB Xvfb)
find_program(XDOTOOL xdotool)
if(XVFB AND XDOTOOL)
  add_test(NAME viewer_window COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer.py
                                      $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR})
  set_tests_properties(viewer_window PROPERTIES TIMEOUT 300)
else()
  if(NOT "$ENV{CI}" STREQUAL "")
    message(FATAL_ERROR "Xvfb or xdotool missing, and CI (CI is set) expects the viewer's window tests")
  endif()
  message(WARNING "Xvfb or xdotool missing: the viewer's window tests are not registered (tools/setup.sh installs them)")
endif()


# phonglab bench --quick: its outputs checked for form and sanity (the timings are not asserted).
add_test(NAME bench_quick COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_bench.py
                                  $<TARGET_FILE:phonglab> ${CMAKE_SOURCE_DIR})
set_tests_properties(bench_quick PROPERTIES TIMEOUT 300)

# The long scripts first: a fresh clone has no CTestCostData.txt, and in declaration order they would start
# after the thousand short gtest cases and leave one core alone at the end (docs/testing.md). COST is only an
# order; each test's TIMEOUT stays its own.
foreach(long_test lab_grade lab_grade_hostile hostile_inputs mutations_apply explain_pixel grade_results
                  viewer_window obj_textures real_models installed bench_quick)
  if(TEST ${long_test})
    set_tests_properties(${long_test} PROPERTIES COST 1000)
  endif()
endforeach()
