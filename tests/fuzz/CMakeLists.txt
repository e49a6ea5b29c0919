# vlp_add_fuzzer(name SOURCE f.cpp LIBS ... CORPUS dir)
# Always builds <name>_regression, which feeds every file of the seed corpus
# to LLVMFuzzerTestOneInput and runs under ctest; with VLP_BUILD_FUZZERS=ON
# (clang) also builds the libFuzzer binary <name>.
function(vlp_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SOURCE;CORPUS" "LIBS" ${ARGN})
  add_executable(${name}_regression ${ARG_SOURCE} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/regression_driver.cpp)
  vlp_target_defaults(${name}_regression)
  target_link_libraries(${name}_regression PRIVATE ${ARG_LIBS})
  add_test(NAME fuzz_regression.${name} COMMAND ${name}_regression ${ARG_CORPUS})
  set_tests_properties(fuzz_regression.${name} PROPERTIES TIMEOUT 300)
  if(VLP_BUILD_FUZZERS)
    add_executable(${name} ${ARG_SOURCE})
    vlp_target_defaults(${name})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  endif()
endfunction()

foreach(dir codec recording proto storage server)
  add_subdirectory(${dir})
endforeach()
