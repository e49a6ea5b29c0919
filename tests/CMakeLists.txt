include(GoogleTest)

# The TLS certificates the tests use (a CA, a server certificate for
# localhost / 127.0.0.1 / ::1, client certificates, a second CA), made with
# openssl into the build tree at build time, never committed
# (scripts/make-test-certificates.sh; it keeps certificates still valid).
set(VLP_TEST_CERTIFICATES_DIR ${CMAKE_BINARY_DIR}/test-certificates)
add_custom_command(
  OUTPUT ${VLP_TEST_CERTIFICATES_DIR}/ca.pem ${VLP_TEST_CERTIFICATES_DIR}/server.pem
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-test-certificates.sh ${VLP_TEST_CERTIFICATES_DIR}
  DEPENDS ${PROJECT_SOURCE_DIR}/scripts/make-test-certificates.sh
  COMMENT "test TLS certificates (openssl)"
  VERBATIM)
add_custom_target(vlp_test_certificates ALL
  DEPENDS ${VLP_TEST_CERTIFICATES_DIR}/ca.pem ${VLP_TEST_CERTIFICATES_DIR}/server.pem)

# vlp_add_test(name SOURCES a.cpp b.cpp LIBS lib1 lib2): one gtest binary,
# its cases discovered into ctest. Test data files live beside the sources.
function(vlp_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  vlp_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE VLP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    VLP_TEST_CERTIFICATES_DIR="${VLP_TEST_CERTIFICATES_DIR}")
  add_dependencies(${name} vlp_test_certificates)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

foreach(dir core auth codec recording sim proto storage evaluation calibration transport server sdk admin tools system web fuzz bench)
  add_subdirectory(${dir})
endforeach()
# The Debian packages, built and unpacked (tests/packaging/package_test.sh).
add_subdirectory(packaging)
