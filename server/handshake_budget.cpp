#include "server/handshake_budget.h"

#include <string>

namespace vlp::server {

std::optional<Refusal> HandshakeBudget::admit(std::size_t body_bytes) {
  if (authenticated_) return std::nullopt;
  ++messages_;
  if (body_bytes > kMaxBodyBytesBeforeHandshake) {
    return Refusal{v1::RESULT_CODE_MESSAGE_TOO_LARGE,
                   "a body of " + std::to_string(body_bytes) + " bytes before a credential is accepted; the limit is " +
                       std::to_string(kMaxBodyBytesBeforeHandshake) +
                       " bytes until a Hello or an AdminRequest with an accepted credential has come",
                   0, true};
  }
  if (messages_ > kMaxMessagesBeforeHandshake) {
    return Refusal{v1::RESULT_CODE_HANDSHAKE_REQUIRED,
                   std::to_string(messages_ - 1) + " messages without an accepted Hello or AdminRequest", 0, true};
  }
  return std::nullopt;
}

bool HandshakeBudget::credential_failed() {
  ++credential_failures_;
  return credential_failures_ >= kMaxCredentialFailuresPerConnection;
}

}  // namespace vlp::server
