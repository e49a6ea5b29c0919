# proto: conversions and result codes (framing tests are the lead's).
vlp_add_test(conversions_test SOURCES conversions_test.cpp LIBS vlp_proto)
vlp_add_test(result_codes_test SOURCES result_codes_test.cpp LIBS vlp_proto)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/framing_test.cpp)
  vlp_add_test(framing_test SOURCES framing_test.cpp LIBS vlp_proto)
endif()
