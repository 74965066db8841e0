# lidcal::cli — the subcommands (typed commands + Run functions) and the thin
# `lidcal` executable.
add_library(lidcal_cli src/check.cc src/calib_command.cc src/fit_commands.cc src/measure_command.cc src/run_command.cc src/init_command.cc src/export_command.cc src/place_command.cc src/place_overlay.cc
            src/report.cc src/report_cg.cc src/report_plots.cc src/head_frame.cc)
add_library(lidcal::cli ALIAS lidcal_cli)
target_include_directories(lidcal_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lidcal_cli PUBLIC lidcal::core lidcal::calib lidcal::fit lidcal::measure lidcal::place PRIVATE lidcal::render opencv_imgcodecs opencv_calib3d TinyGLTF::TinyGLTF)
lidcal_warnings(lidcal_cli)

add_executable(lidcal src/main.cc)
target_link_libraries(lidcal PRIVATE lidcal::cli lidcal::core CLI11::CLI11)
lidcal_warnings(lidcal)
