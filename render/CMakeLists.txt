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

add_executable(lidcal-render tool/render_main.cc)
target_link_libraries(lidcal-render PRIVATE lidcal::render lidcal::core CLI11::CLI11)
lidcal_warnings(lidcal-render)
