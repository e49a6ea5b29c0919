cmake_minimum_required(VERSION 3.25)
project(vlp VERSION 0.1.0 LANGUAGES CXX)

# Module layout and dependency direction: docs/architecture.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The SDK is a shared library built from the static internal modules.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(VLP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VLP_SANITIZE_THREAD "Build with ThreadSanitizer (every target, generated code too)" OFF)
if(VLP_SANITIZE AND VLP_SANITIZE_THREAD)
  message(FATAL_ERROR "VLP_SANITIZE and VLP_SANITIZE_THREAD cannot be combined (ASan and TSan exclude each other)")
endif()
if(VLP_SANITIZE_THREAD)
  # Everything built here is instrumented, so the only uninstrumented code
  # is in Debian's libraries (protobuf, spdlog, sqlite, ...).
  # -Wno-tsan: GCC warns that TSan does not model the fences in Asio's
  # std_fenced_block (its handlers are ordered by mutexes TSan does see).
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)
  add_link_options(-fsanitize=thread)
endif()
option(VLP_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(VLP_BUILD_TESTS "Build unit, system and fuzz-regression tests" ON)
option(VLP_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(VLP_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(VlpCompileOptions)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(libdeflate REQUIRED IMPORTED_TARGET libdeflate>=1.14)
pkg_check_modules(libzstd REQUIRED IMPORTED_TARGET libzstd>=1.5)
# sd_notify, the watchdog and the journal for vlp-server under systemd
# (server/systemd_notifier.h, server/journal_sink.h); libsystemd-dev.
pkg_check_modules(libsystemd REQUIRED IMPORTED_TARGET libsystemd)
# Positions to an MQTT broker (server/mqtt_publisher.h); Debian's libmosquitto-dev.
pkg_check_modules(libmosquitto REQUIRED IMPORTED_TARGET libmosquitto>=2.0)
find_package(Protobuf REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.81 EXACT REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# SHA-256 and random bytes for credentials (auth/); libssl-dev on Debian.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto SSL)

# Every module includes headers by their path from the repository root:
# #include "core/camera_model.h". The SDK's public headers are the exception
# (sdk/include/vlp/...), because firmware sees only those.

# Bottom: pure positioning core, then the file formats around it.
add_subdirectory(core)
add_subdirectory(auth)
add_subdirectory(codec)
add_subdirectory(recording)
add_subdirectory(sim)
add_subdirectory(proto)
add_subdirectory(storage)
add_subdirectory(evaluation)
add_subdirectory(calibration)
add_subdirectory(transport)
# Middle: the service and the library robots link.
add_subdirectory(server)
# The page's own folder is build/web (what the server serves); CMake's
# files for it go beside it.
add_subdirectory(web ${CMAKE_BINARY_DIR}/web-cmake)
add_subdirectory(sdk)
# Top: tools for people.
add_subdirectory(admin)
add_subdirectory(tools)
# What the Debian packages install besides the binaries, and the packages.
add_subdirectory(deploy)
include(VlpPackaging)

if(VLP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
