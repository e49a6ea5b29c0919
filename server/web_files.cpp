#include "server/web_files.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <system_error>

#include "server/http_router.h"

namespace vlp::server {
namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;

struct ContentType {
  std::string_view extension;
  std::string_view type;
};
// What the page consists of; anything else in web_root is not served.
constexpr std::array<ContentType, 8> kContentTypes = {{
    {".html", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".svg", "image/svg+xml"},
    {".png", "image/png"},
    {".json", "application/json"},
    {".txt", "text/plain; charset=utf-8"},  // the libraries' licences
}};

// 'self' only: the page's scripts, styles and the API's origin (connect-src
// 'self' covers the feed's ws:// on the same host and port). Style
// attributes set from script (uPlot sizes its elements) are not inline
// styles in CSP's sense.
constexpr std::string_view kContentSecurityPolicy =
    "default-src 'self'; connect-src 'self'; img-src 'self' data:; object-src 'none'; base-uri 'none'; "
    "form-action 'none'; frame-ancestors 'none'";

bool allowed_segment_byte(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}

bool allowed_segment(std::string_view segment) {
  if (segment.empty() || segment.front() == '.') return false;  // also "." and ".."
  for (char c : segment) {
    if (!allowed_segment_byte(c)) return false;
  }
  return true;
}

HttpResponse not_found(std::string_view message) {
  HttpResponse response = error_response(http::status::not_found, message);
  add_web_security_headers(response);
  return response;
}

// Changes whenever the file is replaced or rewritten (a new build, an upgrade).
std::string entity_tag(std::uintmax_t size, fs::file_time_type modified) {
  char tag[64];
  std::snprintf(tag, sizeof tag, "\"%jx-%llx\"", size,
                static_cast<unsigned long long>(modified.time_since_epoch().count()));
  return tag;
}

bool has_index(const fs::path& folder) {
  std::error_code ec;
  return fs::is_regular_file(folder / "index.html", ec);
}

}  // namespace

std::optional<fs::path> web_relative_path(std::string_view encoded_path) {
  if (encoded_path.size() > kMaxWebPathBytes) return std::nullopt;
  std::string path;
  if (!percent_decode(encoded_path, path)) return std::nullopt;
  if (path.empty() || path.back() == '/') path += "index.html";
  fs::path relative;
  std::size_t segments = 0;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t slash = path.find('/', begin);
    const std::string_view segment = std::string_view(path).substr(begin, slash - begin);
    if (!allowed_segment(segment) || ++segments > kMaxWebPathSegments) return std::nullopt;
    relative /= fs::path(segment);
    if (slash == std::string::npos) break;
    begin = slash + 1;
  }
  return relative;
}

std::optional<std::string_view> web_content_type(const fs::path& file) {
  const std::string extension = file.extension().string();
  for (const ContentType& c : kContentTypes) {
    if (extension == c.extension) return c.type;
  }
  return std::nullopt;
}

void add_web_security_headers(HttpResponse& response) {
  // Beast 1.81 has no field enumerators for the first three.
  response.set("Content-Security-Policy", kContentSecurityPolicy);
  response.set("X-Content-Type-Options", "nosniff");
  response.set("Referrer-Policy", "no-referrer");
  response.set(http::field::x_frame_options, "DENY");
}

fs::path default_web_root() {
  std::error_code ec;
  const fs::path executable = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path folder = executable.parent_path();
  for (const fs::path& candidate : {folder / ".." / "share" / "vlp-server" / "web", folder / ".." / "web"}) {
    if (has_index(candidate)) return fs::weakly_canonical(candidate, ec);
  }
  return {};
}

Status check_web_root(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    return make_error(ErrorCode::kNotFound, "web_root '" + root.string() + "' is not a folder");
  }
  if (!has_index(root)) {
    return make_error(ErrorCode::kNotFound, "web_root '" + root.string() +
                                                "' has no index.html (the build puts the page in <build>/web)");
  }
  return Status::Ok();
}

WebFiles::WebFiles(fs::path root) {
  std::error_code ec;
  if (!root.empty()) root_ = fs::canonical(root, ec);
  if (ec) root_.clear();
}

HttpResponse WebFiles::serve(std::string_view encoded_path, std::string_view if_none_match) const {
  if (root_.empty()) return not_found("the web map is off: no web_root with the page (docs/server.md \"Web map\")");
  const std::optional<fs::path> relative = web_relative_path(encoded_path);
  if (!relative) return not_found("no file of the web map at this path");
  const std::optional<std::string_view> content_type = web_content_type(*relative);
  if (!content_type) return not_found("no file of the web map at this path");
  std::error_code ec;
  // Symlinks resolved: a link inside web_root that points out of it is refused.
  const fs::path file = fs::canonical(root_ / *relative, ec);
  if (ec) return not_found("no file of the web map at this path");
  const fs::path inside = file.lexically_relative(root_);
  if (inside.empty() || *inside.begin() == "..") return not_found("no file of the web map at this path");
  const fs::file_status status = fs::status(file, ec);
  if (ec || !fs::is_regular_file(status)) return not_found("no file of the web map at this path");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size > kMaxWebFileBytes) return not_found("no file of the web map at this path");
  const fs::file_time_type modified = fs::last_write_time(file, ec);
  if (ec) return not_found("no file of the web map at this path");
  const std::string tag = entity_tag(size, modified);

  HttpResponse response(if_none_match == tag ? http::status::not_modified : http::status::ok, 11);
  add_web_security_headers(response);
  response.set(http::field::cache_control, "no-cache");
  response.set(http::field::etag, tag);
  response.set(http::field::content_type, *content_type);
  if (response.result() == http::status::not_modified) return response;
  std::string body(size, '\0');
  std::ifstream in(file, std::ios::binary);
  if (!in.read(body.data(), static_cast<std::streamsize>(size))) {
    return not_found("no file of the web map at this path");
  }
  response.body() = std::move(body);
  return response;
}

}  // namespace vlp::server
