# End-to-end: simulate tiny recordings, replay them, check error bounds.
vlp_add_test(replay_end_to_end_test SOURCES replay_end_to_end_test.cpp LIBS vlp_eval_runner)
# The calibration-draw yardstick of vlp-eval against hand-worked geometry.
vlp_add_test(calibration_draw_test SOURCES calibration_draw_test.cpp LIBS vlp_eval_runner)
