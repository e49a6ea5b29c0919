# System tests: server and SDK over loopback on port 0 with a temporary
# map database (docs/architecture.md). GCC 12 reports false positives from
# inlined Asio code (-Wnull-dereference, -Wmismatched-new-delete on
# coroutine frames); they are silenced for these sources only.

# The server against a raw protocol client: bad input, positions, map upload.
vlp_add_test(server_system_test SOURCES server_system_test.cpp
  LIBS vlp_server vlp_proto vlp_storage vlp_codec vlp_sim vlp_recording nlohmann_json::nlohmann_json)

# The SDK against the real server library: positions of a simulated run
# against truth, reconnection across a server restart (docs/sdk.md). It links
# the static SDK: the server brings vlp_proto too, and the generated protobuf
# code may be linked only once.
vlp_add_test(sdk_server_test SOURCES sdk_server_test.cpp
  LIBS vlp_sdk_static vlp_server vlp_storage vlp_sim vlp_recording vlp_evaluation)

# The server against a hostile raw-socket client: deadlines, budgets,
# throttled credentials, descriptor limits, bomb codes, time stamps (issue 13).
vlp_add_test(hostile_client_test SOURCES hostile_client_test.cpp
  LIBS vlp_server vlp_proto vlp_storage vlp_codec vlp_sim)

# The HTTP side of a real server: every endpoint, promtool on /metrics, and
# bad requests (unknown paths, methods, tokens, oversized and slow headers).
vlp_add_test(http_system_test SOURCES http_system_test.cpp
  LIBS vlp_server vlp_proto vlp_storage vlp_sim vlp_recording nlohmann_json::nlohmann_json)

# The live feed: a WebSocket subscriber while a robot streams (issue 14).
vlp_add_test(feed_system_test SOURCES feed_system_test.cpp
  LIBS vlp_server vlp_proto vlp_storage vlp_sim vlp_recording nlohmann_json::nlohmann_json)

# Positions to a real mosquitto, subscribed with mosquitto_sub: the payload,
# a broker down at start, killed mid-run, refusing the login (issue 14).
vlp_add_test(mqtt_system_test SOURCES mqtt_system_test.cpp
  LIBS vlp_server vlp_proto vlp_storage vlp_sim vlp_recording nlohmann_json::nlohmann_json)

# TLS before any credential: wrong CA, wrong name, plain TCP either way,
# garbage, a handshake that never starts, required client certificates.
vlp_add_test(tls_system_test SOURCES tls_system_test.cpp
  LIBS vlp_sdk_static vlp_server vlp_storage)

set_property(SOURCE server_system_test.cpp sdk_server_test.cpp hostile_client_test.cpp http_system_test.cpp tls_system_test.cpp
  feed_system_test.cpp mqtt_system_test.cpp APPEND PROPERTY
  COMPILE_OPTIONS -Wno-null-dereference -Wno-mismatched-new-delete)

# A survey streamed to the real vlp-server by `vlp-admin replay --survey`,
# status and finish --upload through vlp-admin, the map compared with the
# simulator's reference; bad survey input over the raw protocol.
if(TARGET vlp-server)
  vlp_add_test(survey_stream_test SOURCES survey_stream_test.cpp
    LIBS vlp_proto vlp_calibration vlp_sim vlp_recording vlp_evaluation)
  target_compile_definitions(survey_stream_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(survey_stream_test vlp-server vlp-admin)

  # Surveys that last: kill -9 of a real vlp-server mid-survey, restart on the
  # same data folder, integrity, resume, and the map of all input.
  vlp_add_test(survey_crash_test SOURCES survey_crash_test.cpp
    LIBS vlp_proto vlp_calibration vlp_sim vlp_recording SQLite::SQLite3)
  target_compile_definitions(survey_crash_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(survey_crash_test vlp-server vlp-admin)

  # Resume after a graceful restart, ownership, idle expiry and the memory
  # budget, against the real vlp-server.
  vlp_add_test(survey_lasting_test SOURCES survey_lasting_test.cpp LIBS vlp_proto vlp_core)
  target_compile_definitions(survey_lasting_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(survey_lasting_test vlp-server vlp-admin)
endif()

# Credentials over loopback: building scopes, roles, the bootstrap token,
# revocation ending live sessions (docs/server.md, "Credentials").
vlp_add_test(credentials_system_test SOURCES credentials_system_test.cpp
  LIBS vlp_server vlp_proto vlp_storage vlp_sim vlp_recording)
set_property(SOURCE credentials_system_test.cpp APPEND PROPERTY
  COMPILE_OPTIONS -Wno-null-dereference -Wno-mismatched-new-delete)

# Positioning answered while a survey finish is held in its solver (the
# admin pool apart from the positioning workers).
vlp_add_test(survey_isolation_test SOURCES survey_isolation_test.cpp LIBS vlp_server vlp_proto vlp_storage)
set_property(SOURCE survey_isolation_test.cpp APPEND PROPERTY
  COMPILE_OPTIONS -Wno-null-dereference -Wno-mismatched-new-delete)

# The real vlp-server with NOTIFY_SOCKET and WATCHDOG_USEC set, as systemd
# runs it (deploy/vlp-server.service): READY=1, watchdog pings, STOPPING=1.
if(TARGET vlp-server)
  vlp_add_test(systemd_notify_test SOURCES systemd_notify_test.cpp)
  target_compile_definitions(systemd_notify_test PRIVATE
    VLP_SERVER_BINARY="$<TARGET_FILE:vlp-server>" VLP_ADMIN_BINARY="$<TARGET_FILE:vlp-admin>")
  add_dependencies(systemd_notify_test vlp-server)
endif()
