set(vlp_server_test_sources server_config_test.cpp map_registry_test.cpp
  survey_state_test.cpp survey_budget_test.cpp survey_checkpoint_test.cpp frames_in_flight_test.cpp
  io_loop_test.cpp read_deadlines_test.cpp handshake_budget_test.cpp credential_throttle_test.cpp
  accept_backoff_test.cpp descriptor_budget_test.cpp wire_time_checks_test.cpp hello_learning_test.cpp
  process_metrics_test.cpp robot_board_test.cpp http_request_test.cpp http_router_test.cpp http_auth_test.cpp
  http_api_test.cpp http_service_test.cpp credential_authenticator_test.cpp
  position_feed_test.cpp feed_subprotocol_test.cpp mqtt_topic_test.cpp mqtt_outbox_test.cpp session_state_test.cpp
  answer_handoff_test.cpp web_files_test.cpp)
vlp_add_test(server_unit_test SOURCES ${vlp_server_test_sources}
  LIBS vlp_server vlp_recording nlohmann_json::nlohmann_json)
set_property(SOURCE ${vlp_server_test_sources} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)

# The pipeline on a worker pool with the load generator's rendered crops.
vlp_add_test(robot_pipeline_test
  SOURCES robot_pipeline_test.cpp ${PROJECT_SOURCE_DIR}/tools/loadgen/prepared_scene.cpp
  LIBS vlp_server vlp_sim)
set_property(SOURCE robot_pipeline_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)

# vlp-server under systemd: sd_notify messages on a socket the test binds,
# the journal's fields, the choice of log target.
vlp_add_test(server_systemd_test
  SOURCES systemd_notifier_test.cpp log_fields_test.cpp journal_sink_test.cpp log_target_test.cpp
  LIBS vlp_server)
