#include "server/http_response.h"

#include <nlohmann/json.hpp>

namespace vlp::server {

namespace http = boost::beast::http;

HttpResponse text_response(HttpStatus status, std::string body, std::string_view content_type) {
  HttpResponse response(status, 11);
  response.set(http::field::content_type, content_type);
  response.set(http::field::cache_control, "no-store");  // every answer is live state
  response.body() = std::move(body);
  return response;
}

HttpResponse json_response(HttpStatus status, std::string body) {
  return text_response(status, std::move(body), "application/json");
}

std::string error_json(HttpStatus status, std::string_view message) {
  nlohmann::json error = {{"code", static_cast<unsigned>(status)}, {"message", message}};
  // Replacement characters rather than an exception for bytes that are not UTF-8.
  return nlohmann::json{{"error", std::move(error)}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

HttpResponse error_response(HttpStatus status, std::string_view message) {
  return json_response(status, error_json(status, message));
}

}  // namespace vlp::server
