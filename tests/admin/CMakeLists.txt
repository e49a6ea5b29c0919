# admin: vlp-admin's pieces in process, its client against an in-test fake
# server, and end to end against the real vlp-server.
vlp_add_test(admin_cli_test SOURCES cli_test.cpp text_table_test.cpp endpoint_test.cpp
  LIBS vlp_admin vlp_recording)
vlp_add_test(admin_client_test SOURCES admin_client_test.cpp LIBS vlp_admin Boost::headers Threads::Threads)
# GCC 12 -Wnull-dereference false positives from inlined Asio and std::string
# code (see admin/CMakeLists.txt).
set_property(SOURCE admin_client_test.cpp cli_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)

# End to end: vlp-admin (the binary) against vlp-server started on port 0.
if(TARGET vlp-server)
  vlp_add_test(admin_end_to_end_test SOURCES end_to_end_test.cpp LIBS vlp_recording)
  target_compile_definitions(admin_end_to_end_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(admin_end_to_end_test vlp-server vlp-admin)
  # The disk fills up during an upload (a tmpfs of its own; needs root).
  vlp_add_test(admin_full_disk_test SOURCES full_disk_test.cpp LIBS vlp_recording)
  target_compile_definitions(admin_full_disk_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(admin_full_disk_test vlp-server vlp-admin)
endif()

# vlp-admin replay (the binary) against vlp-server on port 0: a simulated
# recording streamed through the SDK, positions.csv checked against truth.
if(TARGET vlp-server)
  vlp_add_test(admin_replay_test SOURCES replay_command_test.cpp
    LIBS vlp_sim vlp_recording vlp_evaluation vlp_replay vlp_storage Boost::headers Threads::Threads)
  target_compile_definitions(admin_replay_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(admin_replay_test vlp-server vlp-admin)
  # The proxy (tools/netcut/cutting_proxy.h) inlines Asio: GCC 12's false positive.
  set_property(SOURCE replay_command_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
endif()
# Every command of docs/admin-cli.md, the binary run as the doc shows it.
if(TARGET vlp-server)
  vlp_add_test(admin_documented_commands_test SOURCES documented_commands_test.cpp LIBS vlp_sim vlp_recording)
  target_compile_definitions(admin_documented_commands_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(admin_documented_commands_test vlp-server vlp-admin)
endif()
if(VLP_SANITIZE)
  # Under the sanitizers GCC 12 reports uninitialised members inside
  # libstdc++'s <regex> for this file (the instrumentation blinds its flow
  # analysis); the normal build keeps the warning as an error.
  set_property(SOURCE replay_command_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
