# Benchmarks (Google Benchmark) and accuracy programs that print tables against
# ground truth. Not run by ctest: run them by hand, e.g. build/bench/calib_accuracy.
add_executable(calib_accuracy calib_accuracy.cc)
target_link_libraries(calib_accuracy PRIVATE lidcal::calib lidcal::render opencv_calib3d)
lidcal_warnings(calib_accuracy)

add_executable(calib_speed calib_speed.cc)
target_link_libraries(calib_speed PRIVATE lidcal::calib lidcal::render lidcal_apriltag opencv_calib3d benchmark::benchmark)
lidcal_warnings(calib_speed)

add_executable(calib_real calib_real.cc)
target_link_libraries(calib_real PRIVATE lidcal::calib lidcal_apriltag)
target_compile_definitions(calib_real PRIVATE LIDCAL_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
lidcal_warnings(calib_real)

add_executable(deform_speed deform_speed.cc)
target_link_libraries(deform_speed PRIVATE lidcal::fit lidcal::render benchmark::benchmark)
lidcal_warnings(deform_speed)

add_executable(fit_recovery fit_recovery.cc)
target_link_libraries(fit_recovery PRIVATE lidcal::fit lidcal::render)
lidcal_warnings(fit_recovery)

add_executable(measure_iris_accuracy measure_iris_accuracy.cc)
target_link_libraries(measure_iris_accuracy PRIVATE lidcal::measure lidcal::render)
lidcal_warnings(measure_iris_accuracy)

add_executable(measure_accuracy measure_accuracy.cc)
target_link_libraries(measure_accuracy PRIVATE lidcal::measure lidcal::render)
lidcal_warnings(measure_accuracy)

add_executable(measure_speed measure_speed.cc)
target_link_libraries(measure_speed PRIVATE lidcal::measure lidcal::render benchmark::benchmark)
lidcal_warnings(measure_speed)

add_executable(measure_real measure_real.cc)
target_link_libraries(measure_real PRIVATE lidcal::measure nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs)
target_compile_definitions(measure_real PRIVATE LIDCAL_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
lidcal_warnings(measure_real)

add_executable(measure_clinical measure_clinical.cc)
target_link_libraries(measure_clinical PRIVATE lidcal::measure opencv_imgproc opencv_imgcodecs)
lidcal_warnings(measure_clinical)

add_executable(place_meshes place_meshes.cc)
target_link_libraries(place_meshes PRIVATE lidcal::place lidcal::fit lidcal::render)
lidcal_warnings(place_meshes)
