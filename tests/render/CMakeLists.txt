# test_render: the renderer's tests (goldens in tests/golden, pixel checks, the mark, MP4 validity via
# ffprobe, dump round trip). GRANFLOW_REGENERATE_GOLDEN=1 in the environment rewrites the goldens;
# on a golden mismatch the actual and difference images go to $GRANFLOW_TEST_OUTPUT (default: the
# test's working directory).
find_package(GTest REQUIRED)
include(GoogleTest)
find_package(ZLIB REQUIRED)  # test_sinks.cpp checks the PNG files with zlib
add_executable(test_render test_render.cpp test_sinks.cpp test_dump.cpp test_mark.cpp
  test_picture_queue.cpp test_trajectory.cpp)
target_link_libraries(test_render PRIVATE granflow_render GTest::gtest_main granflow_warnings ZLIB::ZLIB)
target_compile_definitions(test_render PRIVATE
  GRANFLOW_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../golden")
gtest_discover_tests(test_render DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# Prints what render::Trajectory reads (tests/lammps/check_lammps.py compares it with LAMMPS).
add_executable(trajectory_probe trajectory_probe.cpp)
target_link_libraries(trajectory_probe PRIVATE granflow_render granflow_warnings)
# A LAMMPS 2D silo (Debian's lmp) read, counted and drawn by granflow against independent Python
# parses and counts, and every malformed trajectory input refused; skipped (77) without lmp.
add_test(NAME cli_lammps_trajectories
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/lammps/cli_lammps.sh $<TARGET_FILE:granflow>
                 $<TARGET_FILE:trajectory_probe> ${CMAKE_SOURCE_DIR}/tests/lammps)
set_tests_properties(cli_lammps_trajectories PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)
# A LIGGGHTS 2D pile (Debian's liggghts) read and counted by granflow against an independent Python
# parse and count, and drawn as a movie; skipped (77) without liggghts.
add_test(NAME cli_liggghts_trajectory
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/liggghts/cli_liggghts.sh $<TARGET_FILE:granflow>
                 $<TARGET_FILE:trajectory_probe> ${CMAKE_SOURCE_DIR}/tests/liggghts)
set_tests_properties(cli_liggghts_trajectory PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)
# granflow analyze on a run's own dumps gives the run's timeseries columns at the dumps' times.
add_test(NAME cli_analyze_own_dumps
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli_analyze.sh $<TARGET_FILE:granflow>
                 ${CMAKE_SOURCE_DIR}/examples/paper_24d.toml)
set_tests_properties(cli_analyze_own_dumps PROPERTIES TIMEOUT 180)
# granflow analyze on a clogging run's own dumps finds the run's clogs and avalanches.
add_test(NAME cli_analyze_clogs
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli_analyze_clogs.sh $<TARGET_FILE:granflow>
                 ${CMAKE_SOURCE_DIR}/examples/clogging.toml)
set_tests_properties(cli_analyze_clogs PROPERTIES TIMEOUT 300)
