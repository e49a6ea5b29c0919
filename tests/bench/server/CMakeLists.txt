set(vlp_server_bench_sources frame_pipeline_bench.cpp ${PROJECT_SOURCE_DIR}/tools/loadgen/prepared_scene.cpp)
vlp_add_benchmark(server_frame_pipeline_bench SOURCES ${vlp_server_bench_sources} LIBS vlp_server vlp_sim)
