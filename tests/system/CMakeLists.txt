# System tests: server and SDK over loopback on port 0 (docs/architecture.md).

# sdk: the SDK against the real server library with a temporary map
# database: positions of a simulated run against truth, reconnection across
# a server restart (docs/sdk.md). The static SDK: this binary also links
# vlp_proto through the server, and the generated protobuf code may be
# linked only once.
vlp_add_test(sdk_server_test
  SOURCES sdk_server_test.cpp
  LIBS vlp_sdk_static vlp_server vlp_storage vlp_sim vlp_recording vlp_evaluation)
