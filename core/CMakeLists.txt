# lidcal::core — image loading, JSON, errors, atomic writes, the session manifest.
add_library(lidcal_core
  src/error.cc
  src/file_io.cc
  src/image_io.cc
  src/json_io.cc
  src/session.cc)
add_library(lidcal::core ALIAS lidcal_core)
target_include_directories(lidcal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lidcal_core
  PUBLIC opencv_core nlohmann_json::nlohmann_json
  PRIVATE opencv_imgproc opencv_imgcodecs JPEG::JPEG)
lidcal_warnings(lidcal_core)
configure_file(include/lidcal/core/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/lidcal/core/version.h @ONLY)
target_include_directories(lidcal_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
