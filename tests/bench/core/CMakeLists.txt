foreach(b solver_bench decoder_bench roi_extractor_bench localizer_bench)
  vlp_add_benchmark(${b} SOURCES ${b}.cpp LIBS vlp_core)
endforeach()
