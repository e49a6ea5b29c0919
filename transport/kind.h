#pragma once
// Which transport a listener or a client uses (transport.h). TLS is the
// default everywhere; plain TCP has to be chosen explicitly. A header of
// its own so that plain configuration values can name it without Asio.

#include <optional>
#include <string_view>

namespace vlp::transport {

enum class Kind { kTls, kPlain };

const char* to_string(Kind kind);                            // "tls", "plain"
std::optional<Kind> parse_kind(std::string_view text);       // "tls", "plain"

}  // namespace vlp::transport
