# Unit tests of the simulator against analytic truth, and a round trip of a
# tiny scenario through the recording readers.
if(NOT TARGET vlp_sim)
  return()
endif()
vlp_add_test(sim_on_fraction_test SOURCES on_fraction_test.cpp LIBS vlp_sim)
vlp_add_test(sim_trajectory_test SOURCES trajectory_test.cpp LIBS vlp_sim)
vlp_add_test(sim_frame_renderer_test SOURCES frame_renderer_test.cpp LIBS vlp_sim)
vlp_add_test(sim_sensor_streams_test SOURCES sensor_streams_test.cpp LIBS vlp_sim)
vlp_add_test(sim_scenario_test SOURCES scenario_test.cpp LIBS vlp_sim)
vlp_add_test(sim_recording_output_test SOURCES recording_output_test.cpp LIBS vlp_sim)
vlp_add_test(sim_calibration_error_test SOURCES calibration_error_test.cpp LIBS vlp_sim)
