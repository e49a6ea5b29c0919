# Wire bodies from an untrusted peer: parse, then FromProto of what they carry.
vlp_add_fuzzer(proto_wire_bodies SOURCE wire_bodies_fuzzer.cpp LIBS vlp_proto
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/wire_bodies)

# Arbitrary byte streams through the frame splitter.
vlp_add_fuzzer(proto_framing SOURCE framing_fuzzer.cpp LIBS vlp_proto
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/framing)
