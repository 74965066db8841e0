# Install rules and packaging: `cmake --install` puts the lidcal executable,
# the stage libraries, their public headers and a CMake package
# (find_package(lidcal CONFIG): lidcal::core, ::calib, ::measure, ::fit,
# ::place) under the prefix; `cpack -G DEB` makes a Debian package of the same.
include(CMakePackageConfigHelpers)

set_target_properties(lidcal_core PROPERTIES EXPORT_NAME core)
set_target_properties(lidcal_calib PROPERTIES EXPORT_NAME calib)
set_target_properties(lidcal_apriltag PROPERTIES EXPORT_NAME apriltag_adapter)
set_target_properties(lidcal_fit PROPERTIES EXPORT_NAME fit)
set_target_properties(lidcal_measure PROPERTIES EXPORT_NAME measure)
set_target_properties(lidcal_place PROPERTIES EXPORT_NAME place)

install(TARGETS lidcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS lidcal_core lidcal_calib lidcal_apriltag lidcal_fit lidcal_measure lidcal_place
        EXPORT lidcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(stage core calib fit measure place)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${stage}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/core/include/lidcal/core/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lidcal/core)
set(lidcal_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/lidcal)
install(EXPORT lidcalTargets NAMESPACE lidcal:: DESTINATION ${lidcal_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lidcalConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/lidcalConfig.cmake
                              INSTALL_DESTINATION ${lidcal_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lidcalConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lidcalConfig.cmake ${PROJECT_BINARY_DIR}/lidcalConfigVersion.cmake
        DESTINATION ${lidcal_cmake_dir})

# The Debian package: the runtime libraries the executable links come from
# dpkg-shlibdeps; building against the installed package needs the -dev
# packages of the libraries the stage libraries use (recommended).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME lidcal)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "lidcal developers <lidcal@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "eyelid rig calibration from head-fixed gaze photos (board scale, lid measurement, muscle fit)")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "opencv-data")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "libopencv-dev, libceres-dev, libapriltag-dev, nlohmann-json3-dev, libeigen3-dev, libjpeg-dev, libpng-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
