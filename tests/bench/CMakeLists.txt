# Google Benchmark programs, one folder per module. Built with
# VLP_BUILD_BENCHMARKS=ON; never run by ctest (speed is not a unit test).
if(NOT VLP_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)

function(vlp_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  vlp_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
endfunction()

foreach(dir core codec sim server)
  add_subdirectory(${dir})
endforeach()
