include(GoogleTest)

# vlp_add_test(name SOURCES a.cpp b.cpp LIBS lib1 lib2): one gtest binary,
# its cases discovered into ctest. Test data files live beside the sources.
function(vlp_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  vlp_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE VLP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

foreach(dir core auth codec recording sim proto storage evaluation calibration server sdk admin tools system fuzz bench)
  add_subdirectory(${dir})
endforeach()
# The Debian packages, built and unpacked (tests/packaging/package_test.sh).
add_subdirectory(packaging)
