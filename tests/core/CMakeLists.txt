# One test binary per core area, each against analytic truth.
foreach(t
    camera_model_test led_map_test frequency_planner_test single_led_solver_test
    multi_led_solver_test roi_extractor_test stripe_decoder_test led_identifier_test
    yaw_synchronizer_test dead_reckoning_test robot_localizer_test bloom_stripes_test
    mount_calibration_test tone_curve_test halo_rows_test time_range_test drop_oldest_queue_test)
  vlp_add_test(${t} SOURCES ${t}.cpp LIBS vlp_core)
endforeach()
