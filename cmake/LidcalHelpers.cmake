# Shared build helpers: one place for warnings and for adding a test.

# lidcal_warnings(TARGET): the project's warning set (STYLE.md: warnings on).
function(lidcal_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wconversion
                                           -Wno-sign-conversion)
  if(LIDCAL_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# lidcal_add_test(NAME name SOURCES a.cc ... LIBS lib ...): one GoogleTest
# executable registered with ctest as NAME (e.g. core/image_io). Tests run from
# the build folder and get the paths they need through environment variables.
function(lidcal_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  string(REPLACE "/" "_" exe "test_${T_NAME}")
  add_executable(${exe} ${T_SOURCES})
  target_link_libraries(${exe} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  lidcal_warnings(${exe})
  add_test(NAME ${T_NAME} COMMAND ${exe})
  set_tests_properties(${T_NAME} PROPERTIES
    ENVIRONMENT "LIDCAL_BIN=$<TARGET_FILE:lidcal>;LIDCAL_RENDER_BIN=$<TARGET_FILE:lidcal-render>;LIDCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR};LIDCAL_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data;LIDCAL_NODE_MODULES=${PROJECT_BINARY_DIR}/npm/node_modules"
    TIMEOUT 600)
endfunction()
