vlp_add_test(evaluation_test SOURCES evaluation_test.cpp LIBS vlp_evaluation)
