# lidcal::fit — the muscle models, rig definitions, the Ceres fit of k(θ), and
# the reference deformer.
add_library(lidcal_fit src/rig.cc src/fit.cc src/deformer.cc)
add_library(lidcal::fit ALIAS lidcal_fit)
target_include_directories(lidcal_fit PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidcal_fit PUBLIC lidcal::core Eigen3::Eigen PRIVATE Ceres::ceres)
lidcal_warnings(lidcal_fit)
