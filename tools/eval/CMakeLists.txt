# vlp-eval: simulate, replay and score the standard scenarios.
add_library(vlp_eval_runner eval_case.cpp calibration_draw.cpp calibration_draws.cpp photo_samples.cpp photo_eval.cpp)
vlp_target_defaults(vlp_eval_runner)
# OpenCV reads the photos' JPEGs (--photos); nothing of it crosses the API.
target_link_libraries(vlp_eval_runner PUBLIC vlp_replay vlp_evaluation vlp_sim
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)

add_executable(vlp-eval main.cpp)
vlp_target_defaults(vlp-eval)
target_link_libraries(vlp-eval PRIVATE vlp_eval_runner CLI11::CLI11)
# GCC 12 reports -Wnull-dereference false positives from std::string code
# it inlines out of CLI11's parser (as server/CMakeLists.txt notes for Asio).
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
