# libFuzzer targets (clang only: configure with CC=clang CXX=clang++ and
# LIDCAL_BUILD_FUZZERS=ON; scripts/fuzz.sh does it). The libraries are built
# with -fsanitize=fuzzer-no-link,address,undefined by that script's flags; the
# targets link the fuzzer's main.
foreach(target manifest rig_definition measurements image obj rig calibration)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_manifest PRIVATE lidcal::core opencv_imgcodecs)
target_link_libraries(fuzz_image PRIVATE lidcal::core)
target_link_libraries(fuzz_rig_definition PRIVATE lidcal::fit)
target_link_libraries(fuzz_measurements PRIVATE lidcal::fit)
target_link_libraries(fuzz_obj PRIVATE lidcal::place)
target_link_libraries(fuzz_rig PRIVATE lidcal::fit)
target_link_libraries(fuzz_calibration PRIVATE lidcal::calib)
add_custom_target(fuzzers DEPENDS fuzz_manifest fuzz_rig_definition fuzz_measurements fuzz_image
                  fuzz_obj fuzz_rig fuzz_calibration)
