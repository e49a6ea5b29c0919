# auth: roles, the token format, hashes and configured-token strength.
vlp_add_test(auth_test SOURCES roles_test.cpp credential_token_test.cpp credential_hash_test.cpp
  token_strength_test.cpp LIBS vlp_auth nlohmann_json::nlohmann_json)
target_compile_definitions(auth_test PRIVATE VLP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
