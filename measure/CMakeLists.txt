# lidcal::measure — eyes, pupil and iris, lid margins and tips (in progress:
# the iris and pupil so far).
add_library(lidcal_measure src/iris.cc)
add_library(lidcal::measure ALIAS lidcal_measure)
target_include_directories(lidcal_measure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lidcal_measure PUBLIC opencv_core PRIVATE opencv_imgproc)
lidcal_warnings(lidcal_measure)
