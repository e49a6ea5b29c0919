# The positioning core: pure (values in, values out), depends on Eigen only.
add_library(vlp_core
  # values and checks
  expected.cpp
  detection.cpp
  camera_model.cpp
  led_map.cpp
  frequency_planner.cpp
  # robot side: finding the lights
  light_blobs.cpp
  light_bloom.cpp
  roi_extractor.cpp
  # server side: decoding and identifying them
  tone_curve.cpp
  disc_fit.cpp
  stripe_period.cpp
  stripe_decoder.cpp
  bloom_stripes.cpp
  halo_rows.cpp
  led_identifier.cpp
  frame_decoder.cpp
  # solving and tracking
  solver_common.cpp
  single_led_solver.cpp
  multi_led_solver.cpp
  yaw_synchronizer.cpp
  dead_reckoning.cpp
  mount_calibration.cpp
  robot_localizer.cpp
)
vlp_target_defaults(vlp_core)
target_link_libraries(vlp_core PUBLIC Eigen3::Eigen)
