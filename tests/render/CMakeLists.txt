# test_render: the renderer's tests (goldens in tests/golden, pixel checks, the mark, MP4 validity via
# ffprobe, dump round trip). GRANFLOW_REGENERATE_GOLDEN=1 in the environment rewrites the goldens;
# on a golden mismatch the actual and difference images go to $GRANFLOW_TEST_OUTPUT (default: the
# test's working directory).
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_render test_render.cpp test_sinks.cpp test_dump.cpp test_mark.cpp
  test_picture_queue.cpp)
target_link_libraries(test_render PRIVATE granflow_render GTest::gtest_main granflow_warnings)
target_compile_definitions(test_render PRIVATE
  GRANFLOW_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../golden")
gtest_discover_tests(test_render DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
