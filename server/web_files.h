#pragma once
// The web map's static files (web/, docs/server.md "Web map"), served under
// /map/ from one folder, web_root. The page needs no credential: it holds
// no data, and asks for a read credential to fetch the data (the JSON API
// and the feed check it as for any client).
//
// What is refused, always as a plain 404 that does not say whether a file
// exists: a path segment that is empty, ".", "..", starts with '.', or has a
// byte outside [A-Za-z0-9._-] after percent-decoding (so no "..", encoded
// "%2e%2e", absolute path, backslash or NUL gets through); a file whose
// real path (symlinks resolved) lies outside web_root; a name whose
// extension is not in the fixed content-type table; anything that is not
// a regular file, or is larger than kMaxWebFileBytes.
//
// Every answer carries the page's security headers (a Content-Security-
// Policy of 'self' only, nosniff, no referrer, no framing). Files carry an
// ETag (size and modification time) and Cache-Control: no-cache, so a
// browser revalidates and gets 304 for what it has.
//
// Thread safety: const member functions only; any thread (the HTTP thread
// calls them). Files are read at each request: they are small and few.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/expected.h"
#include "server/http_response.h"

namespace vlp::server {

// The largest file served; the page's biggest (uPlot) is about 120 KiB.
inline constexpr std::size_t kMaxWebFileBytes = 4u << 20;
// Longer paths or deeper folders are not files of the page.
inline constexpr std::size_t kMaxWebPathBytes = 512;
inline constexpr std::size_t kMaxWebPathSegments = 8;

// The file a URL path below kWebFilesPrefix (http_router.h) names (still percent-encoded, no
// query), relative to web_root: "" and "a/" name index.html in their
// folder. nullopt for what the header says is refused.
std::optional<std::filesystem::path> web_relative_path(std::string_view encoded_path);

// The Content-Type of a file name's extension; nullopt: not served.
std::optional<std::string_view> web_content_type(const std::filesystem::path& file);

// Adds the page's security headers to a response.
void add_web_security_headers(HttpResponse& response);

// web_root when the configuration names none: the first of
// <executable's folder>/../share/vlp-server/web (installed: /usr/bin ->
// /usr/share/vlp-server/web) and <executable's folder>/../web (the build
// tree: build/server -> build/web) that holds an index.html; empty if
// neither does (the page is then off).
std::filesystem::path default_web_root();

// Checks a configured web_root: a folder with an index.html.
Status check_web_root(const std::filesystem::path& root);

class WebFiles {
 public:
  // `root` empty: the page is off; every request is a 404 that says so.
  explicit WebFiles(std::filesystem::path root);

  // GET (or HEAD) of `encoded_path` below kWebFilesPrefix; `if_none_match` is the
  // request's If-None-Match ("" when absent).
  HttpResponse serve(std::string_view encoded_path, std::string_view if_none_match) const;

  // The canonical root ("" when off).
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
};

}  // namespace vlp::server
