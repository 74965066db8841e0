# lidcal::render — the sample-session renderer (exact ground truth), and the
# lidcal-render tool that writes sessions to disk.
add_library(lidcal_render
  src/board.cc
  src/face.cc
  src/face_mesh.cc
  src/mesh_view.cc
  src/raster.cc
  src/render.cc
  src/sample_rig.cc
  src/truth.cc)
add_library(lidcal::render ALIAS lidcal_render)
target_include_directories(lidcal_render
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lidcal_render
  PUBLIC lidcal::core
  PRIVATE lidcal_apriltag opencv_imgproc opencv_imgcodecs)
lidcal_warnings(lidcal_render)
# The session renderer draws the tests' photos and truth. scripts/sanitize.sh
# builds it without the sanitizers through LIDCAL_RENDERER_FLAGS: the suite
# checks the product code, and the instrumented renderer took most of the
# sanitizer suite's time. mesh_view.cc and raster.cc draw the report's CG
# view, product code: they keep the build's flags.
if(LIDCAL_RENDERER_FLAGS)
  set_source_files_properties(src/board.cc src/face.cc src/face_mesh.cc src/render.cc
                              src/sample_rig.cc src/truth.cc tool/render_main.cc
                              PROPERTIES COMPILE_OPTIONS "${LIDCAL_RENDERER_FLAGS}")
endif()

add_executable(lidcal-render tool/render_main.cc)
target_link_libraries(lidcal-render PRIVATE lidcal::render lidcal::core CLI11::CLI11)
lidcal_warnings(lidcal-render)
