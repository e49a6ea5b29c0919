#include "transport/kind.h"

namespace vlp::transport {

const char* to_string(Kind kind) { return kind == Kind::kTls ? "tls" : "plain"; }

std::optional<Kind> parse_kind(std::string_view text) {
  if (text == "tls") return Kind::kTls;
  if (text == "plain") return Kind::kPlain;
  return std::nullopt;
}

}  // namespace vlp::transport
