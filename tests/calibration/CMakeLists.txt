# Unit tests of the calibration module against analytic truth, and an end
# to end run on a small simulated survey.
if(NOT TARGET vlp_calibration)
  return()
endif()
vlp_add_test(calibration_frequency_peaks_test SOURCES frequency_peaks_test.cpp LIBS vlp_calibration)
vlp_add_test(calibration_placement_test SOURCES placement_test.cpp LIBS vlp_calibration)
vlp_add_test(calibration_robust_merge_test SOURCES robust_merge_test.cpp LIBS vlp_calibration)
vlp_add_test(calibration_spatial_clusters_test SOURCES spatial_clusters_test.cpp LIBS vlp_calibration)
vlp_add_test(calibration_map_comparison_test SOURCES map_comparison_test.cpp LIBS vlp_calibration)
vlp_add_test(calibration_survey_solver_test SOURCES survey_solver_test.cpp LIBS vlp_calibration)
if(TARGET vlp_sim)
  vlp_add_test(calibration_end_to_end_test SOURCES end_to_end_test.cpp LIBS vlp_calibration vlp_sim)
endif()
