# lidcal::measure — eyes, pupil and iris, lid margins and tips, head motion and
# displacements in mm (measurements.json).
add_library(lidcal_measure src/close_up_readings.cc src/contour.cc src/eye_pair.cc src/eyes.cc src/fissure.cc src/gaze.cc src/iris.cc src/lid_confidence.cc src/lid_evidence.cc src/lid_options.cc src/lid_paths.cc src/lid_plausibility.cc src/lid_recheck.cc src/lid_score.cc src/lid_tip.cc src/lids.cc src/limbus.cc src/lower_band.cc src/margin_fit.cc src/path.cc src/measure_draw.cc src/measure_options.cc src/measure_photo.cc src/measure_session.cc src/measurements_json.cc)
add_library(lidcal::measure ALIAS lidcal_measure)
target_include_directories(lidcal_measure PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidcal_measure PUBLIC lidcal::core lidcal::calib opencv_core
                      PRIVATE opencv_imgproc opencv_objdetect opencv_video)
lidcal_warnings(lidcal_measure)
if(LIDCAL_HAVE_DLIB)
  target_sources(lidcal_measure PRIVATE src/dlib/face_landmarks.cc)
  target_link_libraries(lidcal_measure PRIVATE dlib::dlib)
else()
  target_sources(lidcal_measure PRIVATE src/dlib/no_dlib.cc)
endif()
