# auth: credentials as values (docs/server.md, "Credentials"): roles and what
# each may do, the token format, salted hashes, and how strong a configured
# token must be. Pure code apart from OpenSSL's SHA-256 and random bytes; the
# store (storage/) keeps the rows, the server (server/) asks these questions.
add_library(vlp_auth
  roles.cpp
  credential_token.cpp
  credential_hash.cpp
  token_strength.cpp
)
vlp_target_defaults(vlp_auth)
target_link_libraries(vlp_auth PUBLIC vlp_core PRIVATE OpenSSL::Crypto)
