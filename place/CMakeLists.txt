# lidcal::place — the lid muscles placed on a face mesh (rig definition).
add_library(lidcal_place src/mesh_topology.cc src/openings.cc src/eyeball.cc src/place.cc src/checks.cc)
add_library(lidcal::place ALIAS lidcal_place)
target_include_directories(lidcal_place PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidcal_place PUBLIC lidcal::core lidcal::fit Eigen3::Eigen PRIVATE Ceres::ceres)
lidcal_warnings(lidcal_place)
