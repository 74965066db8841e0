# GoogleTest suites, one executable each, named like core/json_io in ctest.
lidcal_add_test(NAME core/json_io SOURCES json_io_test.cc LIBS lidcal::core)
lidcal_add_test(NAME core/file_io SOURCES file_io_test.cc LIBS lidcal::core)
lidcal_add_test(NAME core/image_io SOURCES image_io_test.cc LIBS lidcal::core opencv_imgcodecs)
lidcal_add_test(NAME core/session SOURCES session_test.cc LIBS lidcal::core opencv_imgcodecs)
lidcal_add_test(NAME render/ground_truth SOURCES render_test.cc
                LIBS lidcal::render opencv_imgproc opencv_imgcodecs opencv_calib3d apriltag::apriltag)
target_include_directories(test_render_ground_truth PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
lidcal_add_test(NAME cli/check SOURCES cli_check_test.cc LIBS lidcal::core opencv_imgcodecs)
lidcal_add_test(NAME calib/board SOURCES calib_test.cc
                LIBS lidcal::calib lidcal::render opencv_imgproc opencv_imgcodecs)
lidcal_add_test(NAME cli/calib SOURCES cli_calib_test.cc LIBS nlohmann_json::nlohmann_json)
lidcal_add_test(NAME fit/muscle_fit_deform SOURCES fit_test.cc LIBS lidcal::fit Ceres::ceres)
target_include_directories(test_fit_muscle_fit_deform PRIVATE ${PROJECT_SOURCE_DIR}/fit/src)
lidcal_add_test(NAME cli/fit SOURCES cli_fit_test.cc LIBS nlohmann_json::nlohmann_json)
lidcal_add_test(NAME measure/iris SOURCES measure_iris_test.cc LIBS lidcal::measure lidcal::render)
lidcal_add_test(NAME measure/session SOURCES measure_test.cc LIBS lidcal::measure lidcal::render opencv_imgproc)
lidcal_add_test(NAME cli/measure SOURCES cli_measure_test.cc LIBS nlohmann_json::nlohmann_json)
lidcal_add_test(NAME cli/run SOURCES cli_run_test.cc LIBS nlohmann_json::nlohmann_json)
