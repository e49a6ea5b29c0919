# vlp-attack-bench: a good robot's round trip while unauthenticated clients
# attack vlp-server (docs/benchmarks.md). A benchmark, not a CI test.
set(vlp_attack_bench_sources main.cpp ${PROJECT_SOURCE_DIR}/tools/loadgen/server_process.cpp)
add_executable(vlp-attack-bench ${vlp_attack_bench_sources})
vlp_target_defaults(vlp-attack-bench)
target_link_libraries(vlp-attack-bench PRIVATE vlp_sim vlp_proto OpenSSL::SSL Threads::Threads CLI11::CLI11)
