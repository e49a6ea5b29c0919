# System tests: server (and SDK) over loopback on port 0 with a temporary
# database. Each test file is listed only if present, so the SDK engineer
# can append theirs while the server's are being written.
foreach(t IN ITEMS server_protocol_test)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    vlp_add_test(system_${t} SOURCES ${t}.cpp LIBS vlp_server vlp_storage vlp_sim)
    set_property(SOURCE ${t}.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference -Wno-mismatched-new-delete)
  endif()
endforeach()

# The server against a raw protocol client: bad input, positions, map upload.
vlp_add_test(server_system_test SOURCES server_system_test.cpp LIBS vlp_server vlp_proto vlp_storage vlp_codec vlp_sim vlp_recording)
set_property(SOURCE server_system_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference -Wno-mismatched-new-delete)
