find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_core
  test_scene.cpp
  test_collision.cpp
  test_dynamics.cpp
  test_run.cpp
)
target_link_libraries(test_core PRIVATE granflow_core GTest::gtest_main granflow_warnings)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60)

# The program as a user runs it: bad scenes exit 2 and write nothing.
add_test(NAME cli_bad_scene_exits_2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh $<TARGET_FILE:granflow>
                 ${CMAKE_SOURCE_DIR}/examples/paper_24d.toml)

if(GRANFLOW_RENDER)
  add_subdirectory(render)
endif()
