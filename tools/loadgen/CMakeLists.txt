# vlp-loadgen: simulated robots against a server (docs/benchmarks.md).
set(vlp_loadgen_sources main.cpp late_answers.cpp prepared_scene.cpp simulated_robot.cpp server_process.cpp
  feed_subscriber.cpp)
add_executable(vlp-loadgen ${vlp_loadgen_sources})
vlp_target_defaults(vlp-loadgen)
# See server/CMakeLists.txt: GCC 12 false positives inside inlined Asio code
# (and -Wmismatched-new-delete on Asio's recycled coroutine frames).
set_property(SOURCE ${vlp_loadgen_sources} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference -Wno-mismatched-new-delete)
target_link_libraries(vlp-loadgen PRIVATE vlp_admin vlp_sim vlp_codec vlp_proto vlp_transport Boost::headers Threads::Threads CLI11::CLI11)
