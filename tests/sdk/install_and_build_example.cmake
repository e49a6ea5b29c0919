# ctest driver: cmake --install the sdk components into a fresh prefix, then
# configure and build sdk/examples out of tree with find_package(vlp) and
# run the result (no server: it must start, retry, stop and exit 0).
file(REMOVE_RECURSE ${VLP_WORK_DIR})
set(prefix ${VLP_WORK_DIR}/prefix)
set(build ${VLP_WORK_DIR}/example-build)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

# The library (sdk_runtime) and what building against it needs (sdk).
run(${CMAKE_COMMAND} --install ${VLP_BUILD_DIR} --prefix ${prefix} --component sdk_runtime)
run(${CMAKE_COMMAND} --install ${VLP_BUILD_DIR} --prefix ${prefix} --component sdk)
foreach(f include/vlp/client.h lib/cmake/vlp/vlpConfig.cmake lib/cmake/vlp/vlpTargets.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
# The public headers must not drag in the internals.
file(GLOB headers ${prefix}/include/vlp/*.h)
foreach(h IN LISTS headers)
  file(STRINGS ${h} bad REGEX "#include [<\"](boost|google|opencv2|Eigen|core/|proto/|codec/|recording/)")
  if(bad)
    message(FATAL_ERROR "${h} includes an internal header: ${bad}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -G ${VLP_GENERATOR} -S ${VLP_EXAMPLE_DIR} -B ${build} -DCMAKE_PREFIX_PATH=${prefix}
    "-DCMAKE_CXX_FLAGS=${VLP_EXAMPLE_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${VLP_EXAMPLE_FLAGS}")
run(${CMAKE_COMMAND} --build ${build})
# Port 1 on loopback: nothing listens, so the example backs off and ends.
# Over TLS, with the test CA made at build time (tests/CMakeLists.txt).
run(${CMAKE_COMMAND} -E env VLP_CA_FILE=${VLP_BUILD_DIR}/test-certificates/ca.pem ${build}/minimal_robot 127.0.0.1:1 lab-a 1)
if(NOT last_output MATCHES "connection: backoff")
  message(FATAL_ERROR "the example did not report its backoff:\n${last_output}")
endif()
message(STATUS "installed SDK builds and runs the example")
