# A project that uses an installed lidcal through its CMake package (CI's
# install check: scripts/package_check.sh).
cmake_minimum_required(VERSION 3.22)
project(lidcal_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lidcal 0.1 CONFIG REQUIRED)
add_executable(lidcal_consumer main.cc)
target_link_libraries(lidcal_consumer PRIVATE lidcal::calib lidcal::measure lidcal::fit)
