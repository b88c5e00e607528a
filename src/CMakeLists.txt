# One library per part, data flowing one way: scene -> physics -> measure -> render -> app.
add_library(granflow_core
  scene/units.cpp
  scene/reader.cpp
  physics/laws.cpp
  physics/world.cpp
  physics/neighbours.cpp
  physics/sources.cpp
  physics/restitution.cpp
  measure/observables.cpp
  measure/logs.cpp
  measure/run.cpp
)
target_include_directories(granflow_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granflow_core PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX
                                    PRIVATE granflow_warnings)
target_compile_definitions(granflow_core PRIVATE GRANFLOW_BUILD_ID="${GRANFLOW_BUILD_ID}")

if(GRANFLOW_RENDER)
  add_subdirectory(render)
endif()

add_executable(granflow app/main.cpp app/commands.cpp)
target_link_libraries(granflow PRIVATE granflow_core CLI11::CLI11 Threads::Threads granflow_warnings)
if(GRANFLOW_RENDER)
  target_link_libraries(granflow PRIVATE granflow_render)
  target_compile_definitions(granflow PRIVATE GRANFLOW_HAVE_RENDER=1)
endif()
