set(vlp_server_test_sources server_config_test.cpp drop_oldest_queue_test.cpp map_registry_test.cpp
  survey_state_test.cpp frames_in_flight_test.cpp)
vlp_add_test(server_unit_test SOURCES ${vlp_server_test_sources} LIBS vlp_server)
set_property(SOURCE ${vlp_server_test_sources} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
