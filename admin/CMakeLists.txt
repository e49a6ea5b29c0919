# admin: vlp-admin, the operators' CLI (docs/admin-cli.md). Everything but
# main() is a library so tests run the CLI in process.
add_library(vlp_admin STATIC
  endpoint.cpp
  admin_client.cpp
  text_table.cpp
  cli.cpp
  commands/command_context.cpp
  commands/map_commands.cpp
  commands/session_commands.cpp
  commands/plan_command.cpp
  commands/calibrate_command.cpp
  commands/replay_command.cpp
  commands/survey_commands.cpp
  commands/credential_commands.cpp
)
vlp_target_defaults(vlp_admin)
target_link_libraries(vlp_admin
  PUBLIC vlp_core vlp_proto vlp_transport
  PRIVATE vlp_auth vlp_recording vlp_calibration vlp_evaluation vlp_sdk_static Boost::headers Threads::Threads CLI11::CLI11)
# GCC 12 reports -Wnull-dereference false positives from code it inlines
# out of Asio and CLI11 (std::string internals; see server/CMakeLists.txt).
# Only the files that include those headers opt out.
set_property(SOURCE admin_client.cpp cli.cpp commands/command_context.cpp commands/map_commands.cpp commands/session_commands.cpp
  commands/plan_command.cpp commands/calibrate_command.cpp commands/replay_command.cpp commands/survey_commands.cpp commands/credential_commands.cpp main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)

add_executable(vlp-admin main.cpp)
vlp_target_defaults(vlp-admin)
target_link_libraries(vlp-admin PRIVATE vlp_admin)
install(TARGETS vlp-admin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT admin)
