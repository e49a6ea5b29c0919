# evaluation: scoring positions and detections against truth (see
# docs/architecture.md and docs/evaluation.md).
add_library(vlp_evaluation
  error_stats.cpp
  truth_track.cpp
  position_score.cpp
  detection_score.cpp
  score_table.cpp
  recording_score.cpp
  imaging_truth.cpp
  answer_comparison.cpp
)
vlp_target_defaults(vlp_evaluation)
target_link_libraries(vlp_evaluation PUBLIC vlp_core vlp_recording)
