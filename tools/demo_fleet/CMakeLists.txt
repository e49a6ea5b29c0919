# vlp-demo-fleet: the demo's simulated robots (docs/sdk.md). Links the SDK
# as firmware does (vlp::sdk, public API only) and the simulator to render
# the recording it streams.
add_executable(vlp-demo-fleet
  main.cpp
  demo_recording.cpp
  demo_robot.cpp
  fleet_table.cpp
)
vlp_target_defaults(vlp-demo-fleet)
# GCC 12 reports -Wnull-dereference false positives inside CLI11's inlined
# std::string code (as in sim/ and tools/replay/).
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
target_link_libraries(vlp-demo-fleet PRIVATE vlp::sdk vlp_sim vlp_recording vlp_evaluation CLI11::CLI11 Threads::Threads)
install(TARGETS vlp-demo-fleet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT demo)
