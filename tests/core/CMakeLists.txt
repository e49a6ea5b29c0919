# One test binary per core area; each listed only once its sources exist.
set(core_tests
  camera_model_test led_map_test frequency_planner_test single_led_solver_test
  multi_led_solver_test roi_extractor_test stripe_decoder_test led_identifier_test
  yaw_synchronizer_test dead_reckoning_test robot_localizer_test)
foreach(t IN LISTS core_tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    vlp_add_test(${t} SOURCES ${t}.cpp LIBS vlp_core)
  endif()
endforeach()
