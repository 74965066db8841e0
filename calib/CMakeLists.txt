# lidcal_apriltag — private RAII adapter over the AprilTag 3 C library (used by
# calib's detector and by the renderer's tag drawing).
add_library(lidcal_apriltag STATIC src/apriltag/apriltag_adapter.cc)
target_include_directories(lidcal_apriltag PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src/apriltag>)
target_link_libraries(lidcal_apriltag PUBLIC opencv_core PRIVATE apriltag::apriltag apriltag::apriltag-utils)
lidcal_warnings(lidcal_apriltag)

# lidcal::calib — board detection, homography, scale, intrinsics.
add_library(lidcal_calib src/calib.cc src/identify.cc src/tag_layout.cc src/board_extent.cc)
add_library(lidcal::calib ALIAS lidcal_calib)
target_include_directories(lidcal_calib PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidcal_calib
  PUBLIC lidcal::core opencv_core
  PRIVATE lidcal_apriltag opencv_imgproc opencv_calib3d opencv_video)
lidcal_warnings(lidcal_calib)
