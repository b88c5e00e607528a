# Bad input (issue 6). The libFuzzer target needs clang; the corpus replay runs in every build.
option(GRANFLOW_FUZZ "Build the libFuzzer target fuzz_scene (clang only; see run_fuzz.sh)" OFF)
if(GRANFLOW_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_executable(fuzz_scene fuzz_scene.cpp)
  target_link_libraries(fuzz_scene PRIVATE granflow_core)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
