# proto: framing, conversions and result codes.
vlp_add_test(conversions_test SOURCES conversions_test.cpp LIBS vlp_proto)
vlp_add_test(result_codes_test SOURCES result_codes_test.cpp LIBS vlp_proto)
vlp_add_test(framing_test SOURCES framing_test.cpp LIBS vlp_proto)
vlp_add_test(encode_message_test SOURCES encode_message_test.cpp LIBS vlp_proto)
