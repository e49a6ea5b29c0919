vlp_add_fuzzer(server_client_message SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/client_message_fuzz.cpp LIBS vlp_server
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
