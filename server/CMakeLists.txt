# server: the Boost.Asio positioning service (docs/server.md).
set(vlp_server_sources
  server_config.cpp
  metrics.cpp
  metrics_http.cpp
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
  session.cpp
  io_loop.cpp
  server.cpp
)
add_library(vlp_server ${vlp_server_sources})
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
  PUBLIC vlp_core vlp_auth vlp_codec vlp_proto vlp_storage vlp_calibration Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(vlp-server main.cpp)
vlp_target_defaults(vlp-server)
target_link_libraries(vlp-server PRIVATE vlp_server CLI11::CLI11)
install(TARGETS vlp-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
