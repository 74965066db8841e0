# lidcal::core — image loading and turning, JSON, errors, atomic writes, the session manifest.
add_library(lidcal_core
  src/error.cc
  src/file_io.cc
  src/image_io.cc
  src/json_io.cc
  src/session.cc
  src/turn.cc)
add_library(lidcal::core ALIAS lidcal_core)
target_include_directories(lidcal_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidcal_core
  PUBLIC opencv_core nlohmann_json::nlohmann_json
  PRIVATE opencv_imgproc opencv_imgcodecs JPEG::JPEG)
lidcal_warnings(lidcal_core)
# The commit the build is configured at ("unknown" outside a git checkout);
# reconfigured when HEAD moves.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE LIDCAL_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_rc)
if(NOT git_rc EQUAL 0 OR NOT LIDCAL_GIT_COMMIT)
  set(LIDCAL_GIT_COMMIT "unknown")
endif()
foreach(head .git/HEAD .git/refs/heads/main .git/packed-refs)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${head})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${head})
  endif()
endforeach()
configure_file(include/lidcal/core/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/lidcal/core/version.h @ONLY)
target_include_directories(lidcal_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
