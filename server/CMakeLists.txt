# server: the Boost.Asio positioning service (docs/server.md).
set(vlp_server_sources
  server_config.cpp
  log_fields.cpp
  journal_sink.cpp
  log_target.cpp
  systemd_notifier.cpp
  prometheus_text.cpp
  metrics.cpp
  process_metrics.cpp
  build_info.cpp
  building_counters.cpp
  robot_board.cpp
  http_request.cpp
  http_response.cpp
  http_router.cpp
  http_auth.cpp
  position_json.cpp
  http_api.cpp
  feed_messages.cpp
  feed_subprotocol.cpp
  position_feed.cpp
  mqtt_topic.cpp
  mqtt_outbox.cpp
  mqtt_publisher.cpp
  feed_session.cpp
  web_files.cpp
  http_service.cpp
  http_server.cpp
  map_registry.cpp
  store_map_source.cpp
  client_message.cpp
  sensor_checks.cpp
  handshake.cpp
  credential_authenticator.cpp
  admin_permissions.cpp
  credential_admin.cpp
  revocation_watch.cpp
  handshake_budget.cpp
  read_deadlines.cpp
  credential_throttle.cpp
  accept_backoff.cpp
  descriptor_budget.cpp
  wire_replies.cpp
  wire_inputs.cpp
  wire_answers.cpp
  crop_decoding.cpp
  learning_saver.cpp
  robot_continuity.cpp
  robot_pipeline.cpp
  session_registry.cpp
  frames_in_flight.cpp
  survey_checks.cpp
  survey_owner.cpp
  survey_budget.cpp
  survey_state.cpp
  survey_checkpointer.cpp
  survey_registry.cpp
  survey_pipeline.cpp
  survey_admin.cpp
  admin_handler.cpp
  session_state.cpp
  robot_stream.cpp
  positioning_handler.cpp
  survey_handler.cpp
  admin_session_handler.cpp
  answer_handoff.cpp
  session.cpp
  io_loop.cpp
  server.cpp
)
# build_info.h's values: `git describe` of the tree at every build, written
# only when it changed (cmake/VlpBuildInfo.cmake).
set(vlp_build_info_values ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info_values.cpp)
add_custom_target(vlp_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
    -DOUT=${vlp_build_info_values} -P ${PROJECT_SOURCE_DIR}/cmake/VlpBuildInfo.cmake
  BYPRODUCTS ${vlp_build_info_values}
  COMMENT "vlp build info (git describe)"
  VERBATIM)

add_library(vlp_server ${vlp_server_sources} ${vlp_build_info_values})
add_dependencies(vlp_server vlp_build_info)
vlp_target_defaults(vlp_server)
# GCC 12 reports -Wnull-dereference false positives from code it inlines out
# of Asio (detail/impl/scheduler.ipp) and libstdc++ (<streambuf>); the
# warning stays on for the rest of the project. Source-level options come
# after the shared target options, so this wins. Tests and tools that use
# Asio call vlp_asio_sources() on theirs.
function(vlp_asio_sources)
  set_property(SOURCE ${ARGN} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
endfunction()
set_property(SOURCE ${vlp_server_sources} main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
target_link_libraries(vlp_server
  PUBLIC vlp_core vlp_auth vlp_codec vlp_proto vlp_storage vlp_calibration vlp_transport Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::libsystemd PkgConfig::libmosquitto)

add_executable(vlp-server main.cpp)
vlp_target_defaults(vlp-server)
target_link_libraries(vlp-server PRIVATE vlp_server CLI11::CLI11)
install(TARGETS vlp-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT server)
