if(NOT TARGET vlp_sim)
  return()
endif()
vlp_add_benchmark(sim_render_bench SOURCES render_bench.cpp LIBS vlp_sim vlp_codec)
