# SDK tests: unit tests of the pieces (linked against the static form of
# the SDK to reach internals the shared library hides), the client against a scripted
# fake server over loopback, and the install + find_package consumer test.
vlp_add_test(sdk_unit_test
  SOURCES
    backoff_test.cpp
    result_mapping_test.cpp
    subscription_test.cpp
    connection_state_machine_test.cpp
    clock_offset_test.cpp
    client_config_test.cpp
  LIBS vlp_sdk_static)

vlp_add_test(sdk_loopback_test
  SOURCES client_loopback_test.cpp fake_server.cpp
  LIBS vlp_sdk_static vlp_recording vlp_proto)

# Installs the SDK into a temporary prefix and builds sdk/examples against it
# with find_package(vlp), as firmware would, then runs the example.
# A sanitizer build's SDK needs the sanitizer runtime loaded first, so the
# example is built with the same -fsanitize flags.
set(vlp_example_flags "")
if(VLP_SANITIZE)
  set(vlp_example_flags "-fsanitize=address,undefined")
elseif(VLP_SANITIZE_THREAD)
  set(vlp_example_flags "-fsanitize=thread")
endif()
add_test(NAME sdk_install_and_find_package
  COMMAND ${CMAKE_COMMAND}
    -DVLP_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DVLP_EXAMPLE_FLAGS=${vlp_example_flags}
    -DVLP_EXAMPLE_DIR=${PROJECT_SOURCE_DIR}/sdk/examples
    -DVLP_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
    -DVLP_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_example.cmake)
set_tests_properties(sdk_install_and_find_package PROPERTIES TIMEOUT 600)
