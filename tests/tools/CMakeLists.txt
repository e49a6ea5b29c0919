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
# vlp-netcut's arguments (tools/netcut/main.cpp): no cut rule, a port out of range.
add_test(NAME netcut_without_a_cut_rule_says_so COMMAND vlp-netcut --to 7700)
set_tests_properties(netcut_without_a_cut_rule_says_so PROPERTIES
  PASS_REGULAR_EXPRESSION "give --cut-every-ms or --cut-every-bytes")
add_test(NAME netcut_refuses_a_port_out_of_range COMMAND vlp-netcut --to 70000 --cut-every-ms 300)
set_tests_properties(netcut_refuses_a_port_out_of_range PROPERTIES PASS_REGULAR_EXPRESSION "not in range")
