# calibration: building a building's LED map from a survey drive (issue 4,
# docs/calibration.md): placement, spectral peaks, spatial separation, robust
# merge, comparison with a reference, and a picture to check it by.
add_library(vlp_calibration
  pose_track.cpp
  placement.cpp
  robust_merge.cpp
  frequency_peaks.cpp
  spatial_clusters.cpp
  rigid_alignment.cpp
  map_comparison.cpp
  survey_solver.cpp
  survey_accumulator.cpp
  recording_survey.cpp
  survey_map_file.cpp
  survey_report.cpp
  survey_picture.cpp
)
vlp_target_defaults(vlp_calibration)
target_link_libraries(vlp_calibration
  PUBLIC vlp_core vlp_codec vlp_recording
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
