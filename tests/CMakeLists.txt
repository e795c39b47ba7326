find_package(GTest REQUIRED)
add_executable(phonglab_tests placeholder.cpp)
target_link_libraries(phonglab_tests PRIVATE phonglab_engine GTest::gtest_main)
