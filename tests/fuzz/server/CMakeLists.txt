vlp_add_fuzzer(server_client_message SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/client_message_fuzz.cpp LIBS vlp_server
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
vlp_add_fuzzer(server_http_request SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/http_request_fuzz.cpp LIBS vlp_server
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/http_corpus)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/http_request_fuzz.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
