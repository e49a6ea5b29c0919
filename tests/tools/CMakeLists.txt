# End-to-end: simulate tiny recordings, replay them, check error bounds.
vlp_add_test(replay_end_to_end_test SOURCES replay_end_to_end_test.cpp LIBS vlp_eval_runner)
# The same under real LED kinds: bare LEDs in halos, diffused bulbs.
vlp_add_test(real_led_cases_test SOURCES real_led_cases_test.cpp LIBS vlp_eval_runner)
# The calibration-draw yardstick of vlp-eval against hand-worked geometry.
vlp_add_test(calibration_draw_test SOURCES calibration_draw_test.cpp LIBS vlp_eval_runner)
# vlp-loadgen's late-answer bursts (how a run's misses are placed in time).
vlp_add_test(late_answers_test SOURCES late_answers_test.cpp ${PROJECT_SOURCE_DIR}/tools/loadgen/late_answers.cpp)
# Issue 12's edge-strip regressions rebuilt with the simulator: a strip light
# cut by the image edge beside an LED (moving; harsh imaging).
vlp_add_test(edge_strip_test SOURCES edge_strip_test.cpp LIBS vlp_eval_runner)
