# sdk: libvlp_sdk.so, what robot firmware links (docs/sdk.md).
#
# The sources build once, as an object library: the shared library is made
# of them, and the unit tests link them directly to reach internals the
# shared library hides. Only what VLP_SDK_EXPORT marks is exported; the
# internal static modules are linked PRIVATE and their symbols hidden too
# (--exclude-libs), so firmware sees the API of sdk/include/vlp/ and nothing
# else, and may link its own protobuf or OpenCV without clashes.
set(vlp_sdk_sources
  src/backoff.cpp
  src/callback_list.h
  src/client.cpp
  src/clock_offset.cpp
  src/config_validation.cpp
  src/connection_state_machine.cpp
  src/enum_names.cpp
  src/frame_pipeline.cpp
  src/network_link.cpp
  src/outbox.cpp
  src/recorder.cpp
  src/result_mapping.cpp
  src/subscription.cpp
  src/wire_messages.cpp
)
set(vlp_sdk_public_headers
  include/vlp/client.h
  include/vlp/export.h
  include/vlp/result.h
  include/vlp/subscription.h
  include/vlp/types.h
)

# GCC 12 reports -Wnull-dereference false positives from Asio internals it
# inlines into the network thread (as in server/CMakeLists.txt).
set_property(SOURCE src/network_link.cpp src/client.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)

add_library(vlp_sdk_objects OBJECT ${vlp_sdk_sources} ${vlp_sdk_public_headers})
vlp_target_defaults(vlp_sdk_objects)
target_include_directories(vlp_sdk_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(vlp_sdk_objects PRIVATE VLP_SDK_BUILDING)
set_target_properties(vlp_sdk_objects PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(vlp_sdk_objects
  PUBLIC vlp_core vlp_codec vlp_proto vlp_recording vlp_transport Boost::headers Threads::Threads)

add_library(vlp_sdk SHARED)
add_library(vlp::sdk ALIAS vlp_sdk)
target_sources(vlp_sdk PRIVATE $<TARGET_OBJECTS:vlp_sdk_objects>)
target_link_libraries(vlp_sdk PRIVATE vlp_core vlp_codec vlp_proto vlp_recording vlp_transport Threads::Threads)
target_include_directories(vlp_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vlp_sdk PUBLIC cxx_std_20)
target_link_options(vlp_sdk PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/vlp_sdk.map)
set_property(TARGET vlp_sdk APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/vlp_sdk.map)
set_target_properties(vlp_sdk PROPERTIES
  OUTPUT_NAME vlp_sdk
  EXPORT_NAME sdk
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# In-tree programs that link internal modules themselves (vlp_proto above
# all) must use this static form: the shared library carries its own copy of
# the generated protobuf code, and two copies registering vlp/v1/*.proto in
# libprotobuf's one descriptor pool abort at start-up. Same API, same code.
add_library(vlp_sdk_static STATIC $<TARGET_OBJECTS:vlp_sdk_objects>)
target_include_directories(vlp_sdk_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vlp_sdk_static
  PUBLIC vlp_core vlp_codec vlp_proto vlp_recording vlp_transport Boost::headers Threads::Threads)

# The example firmware, built in the tree against the same target name an
# installed package provides (vlp::sdk).
add_executable(vlp-minimal-robot examples/minimal_robot.cpp)
vlp_target_defaults(vlp-minimal-robot)
target_link_libraries(vlp-minimal-robot PRIVATE vlp::sdk)

# Install: find_package(vlp REQUIRED) + target_link_libraries(app PRIVATE vlp::sdk).
# Two components, as Debian splits a library (cmake/VlpPackaging.cmake):
# sdk_runtime, the versioned library a robot needs to run firmware
# (libvlp-sdk0); sdk, what building firmware needs besides: headers, the
# libvlp_sdk.so link, the CMake package, the example (libvlp-sdk-dev).
include(CMakePackageConfigHelpers)
set(vlp_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/vlp)
install(TARGETS vlp_sdk EXPORT vlpTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk_runtime NAMELINK_COMPONENT sdk
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${vlp_sdk_public_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vlp COMPONENT sdk)
install(EXPORT vlpTargets NAMESPACE vlp:: DESTINATION ${vlp_cmake_dir} COMPONENT sdk)
configure_package_config_file(cmake/vlpConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/vlpConfig.cmake
  INSTALL_DESTINATION ${vlp_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vlpConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vlpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/vlpConfigVersion.cmake
  DESTINATION ${vlp_cmake_dir} COMPONENT sdk)
install(FILES examples/minimal_robot.cpp examples/CMakeLists.txt
  DESTINATION ${CMAKE_INSTALL_DATADIR}/vlp/examples COMPONENT sdk)
