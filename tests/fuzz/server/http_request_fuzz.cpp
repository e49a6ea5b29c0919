// The HTTP side without a socket: any bytes through the request parser
// (http_request.h) with its limits; a request it accepts goes through the
// router and the read-credential check as the service would, and a web
// map path through web_files.h's check. Nothing here may crash, a refusal
// is always one of the statuses it documents, and a web path that passes
// stays below web_root.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "server/credential_authenticator.h"
#include "server/http_auth.h"
#include "server/http_request.h"
#include "server/http_router.h"
#include "server/web_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace http = boost::beast::http;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const vlp::server::HttpParse parsed = vlp::server::parse_http_request(bytes);
  if (parsed.consumed > size) std::abort();
  if (parsed.state == vlp::server::HttpParse::State::kRefused) {
    const auto s = parsed.error.status;
    if (s != http::status::bad_request && s != http::status::payload_too_large &&
        s != http::status::request_header_fields_too_large) {
      std::abort();
    }
    return 0;
  }
  if (parsed.state != vlp::server::HttpParse::State::kComplete) return 0;
  const auto routed = vlp::server::route_request(parsed.request.method(), parsed.request.target());
  if (const auto* match = std::get_if<vlp::server::RouteMatch>(&routed)) {
    if (match->building.size() > vlp::server::kMaxRoutedBuildingBytes) std::abort();
    if (match->route == vlp::server::HttpRoute::kWebFile) {
      if (const auto relative = vlp::server::web_relative_path(match->web_path)) {
        if (relative->is_absolute()) std::abort();
        for (const auto& part : *relative) {
          if (part.empty() || part.string().front() == '.') std::abort();
        }
      }
      return 0;
    }
    // No stored credentials: any token is checked as the configured ones
    // would be, and a vlp1-shaped one is parsed.
    static vlp::server::CredentialAuthenticator authenticator("fuzz-bootstrap-token", "", nullptr);
    const auto header = parsed.request.find(http::field::authorization);
    std::string_view authorization;
    if (header != parsed.request.end()) authorization = header->value();
    (void)vlp::server::check_read_credential(authorization, vlp::auth::Action::kReadMaps, match->building,
                                             authenticator);
  }
  return 0;
}
