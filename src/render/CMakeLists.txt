# granflow_render: the headless OSMesa renderer, image I/O (PNG, MP4), image comparison and the
# per-grain dump. It depends on nothing else in granflow: its only input is render::Frame.
# The GLSL sources in shaders/ are embedded into the library at build time (embed_shaders.cmake),
# so no file is read at run time except the font.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # PNG writing (image.cpp)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
find_package(ZLIB REQUIRED)  # the trajectory readers' .gz files

set(GRANFLOW_SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../shaders)
set(GRANFLOW_SHADERS
  ${GRANFLOW_SHADER_DIR}/grain.vert
  ${GRANFLOW_SHADER_DIR}/grain.frag
  ${GRANFLOW_SHADER_DIR}/grain_point.vert
  ${GRANFLOW_SHADER_DIR}/line.vert
  ${GRANFLOW_SHADER_DIR}/line.frag
  ${GRANFLOW_SHADER_DIR}/rect.vert
  ${GRANFLOW_SHADER_DIR}/rect.frag
  ${GRANFLOW_SHADER_DIR}/text.vert
  ${GRANFLOW_SHADER_DIR}/text.frag
)
set(GRANFLOW_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
add_custom_command(
  OUTPUT ${GRANFLOW_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${GRANFLOW_SHADER_CPP} "-DINPUTS=${GRANFLOW_SHADERS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${GRANFLOW_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

add_library(granflow_render STATIC
  camera.cpp
  colour.cpp
  dump.cpp
  export.cpp
  font.cpp
  gl_context.cpp
  image.cpp
  lammps_dump.cpp
  line_reader.cpp
  picture_queue.cpp
  renderer.cpp
  renderer_gl.cpp
  renderer_instances.cpp
  renderer_ui.cpp
  shader.cpp
  sink.cpp
  trajectory.cpp
  ${GRANFLOW_SHADER_CPP}
)
granflow_part(granflow_render render)
target_link_libraries(granflow_render
  PRIVATE PkgConfig::OSMESA PkgConfig::LIBAV PkgConfig::LIBDEFLATE PNG::PNG Freetype::Freetype ZLIB::ZLIB
          Threads::Threads)
