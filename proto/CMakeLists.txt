# Wire protocol v1: protobuf messages, framing, and the conversions between
# them and core types (kept here, in one place).
set(vlp_proto_files
  vlp/v1/common.proto
  vlp/v1/robot.proto
  vlp/v1/admin.proto
)
add_library(vlp_proto_messages STATIC ${vlp_proto_files})
protobuf_generate(TARGET vlp_proto_messages
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(vlp_proto_messages SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(vlp_proto_messages PUBLIC protobuf::libprotobuf)

add_library(vlp_proto framing.cpp conversions.cpp encode_message.cpp result_codes.cpp)
vlp_target_defaults(vlp_proto)
target_link_libraries(vlp_proto PUBLIC vlp_core vlp_proto_messages)
