# sim: the rolling-shutter simulator (library vlp_sim) and the vlp-sim CLI
# that writes recordings (../shared/recording-format.md).
set(vlp_sim_sources
  random.cpp
  on_fraction.cpp
  trajectory.cpp
  light_source.cpp
  camera_pose.cpp
  gaussian_blur.cpp
  frame_renderer.cpp
  sensor_streams.cpp
  calibration_error.cpp
  scenario.cpp
  scenario_common.cpp
  scenario_grid.cpp
  scenario_grid_harsh.cpp
  scenario_moving.cpp
  scenario_interference.cpp
  scenario_fast_id.cpp
  scenario_moving_lowfreq.cpp
  scenario_survey.cpp
  scenario_real_leds.cpp
  simulation.cpp
  recording_output.cpp
)
add_library(vlp_sim ${vlp_sim_sources})
vlp_target_defaults(vlp_sim)
target_link_libraries(vlp_sim PUBLIC vlp_core vlp_codec vlp_recording PRIVATE Threads::Threads)

add_executable(vlp-sim main.cpp)
vlp_target_defaults(vlp-sim)
target_link_libraries(vlp-sim PRIVATE vlp_sim CLI11::CLI11)
# GCC 12 reports -Wnull-dereference false positives inside CLI11's inlined
# string helpers (CLI::detail::split); silenced for the CLI's one file only.
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
