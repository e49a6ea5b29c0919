// The web map's static files: what is served with which headers, and that
// nothing outside web_root is (traversal plain and encoded, absolute
// paths, symlinks out, hidden files, unknown types, oversized files).
#include "server/web_files.h"

#include <fstream>
#include <unistd.h>

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;

void write(const fs::path& file, std::string_view text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

class WebFilesTest : public ::testing::Test {
 protected:
  WebFilesTest() : scratch(fs::temp_directory_path() / ("vlp-web-files-" + std::to_string(::getpid()))) {
    fs::remove_all(scratch);
    root = scratch / "web";
    write(root / "index.html", "<!doctype html><title>map</title>");
    write(root / "app.js", "export const x = 1;");
    write(root / "vendor" / "lib" / "lib.css", "body {}");
    write(root / "vendor" / "lib" / "LICENSE.txt", "MIT");
    write(root / ".hidden.js", "secret");
    write(root / "data.bin", "bytes");
    write(scratch / "secret.txt", "outside web_root");
    fs::create_symlink(scratch / "secret.txt", root / "out.txt");
    fs::create_symlink(root / "app.js", root / "alias.js");
    write(root / "big.js", "");
    fs::resize_file(root / "big.js", kMaxWebFileBytes + 1);
  }
  ~WebFilesTest() override { fs::remove_all(scratch); }

  HttpResponse get(std::string_view path, std::string_view if_none_match = {}) const {
    return WebFiles(root).serve(path, if_none_match);
  }

  fs::path scratch;
  fs::path root;
};

TEST_F(WebFilesTest, ServesThePageWithItsTypeSecurityHeadersAndAnEntityTag) {
  const HttpResponse index = get("");
  ASSERT_EQ(index.result(), http::status::ok);
  EXPECT_EQ(index.body(), "<!doctype html><title>map</title>");
  EXPECT_EQ(index[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_NE(index["Content-Security-Policy"].find("default-src 'self'"), std::string::npos);
  EXPECT_EQ(index["X-Content-Type-Options"], "nosniff");
  EXPECT_EQ(index[http::field::cache_control], "no-cache");
  EXPECT_FALSE(index[http::field::etag].empty());

  EXPECT_EQ(get("app.js")[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get("vendor/lib/lib.css")[http::field::content_type], "text/css; charset=utf-8");
  EXPECT_EQ(get("vendor/lib/LICENSE.txt").body(), "MIT");
  EXPECT_EQ(get("vendor/lib/").result(), http::status::not_found) << "no index.html there";
  EXPECT_EQ(get("ap%70.js").body(), "export const x = 1;") << "percent-decoded";
}

TEST_F(WebFilesTest, AMatchingIfNoneMatchIs304WithoutABody) {
  const std::string tag(get("app.js")[http::field::etag]);
  const HttpResponse again = get("app.js", tag);
  EXPECT_EQ(again.result(), http::status::not_modified);
  EXPECT_TRUE(again.body().empty());
  EXPECT_EQ(get("app.js", "\"other\"").result(), http::status::ok);
}

TEST_F(WebFilesTest, NothingOutsideTheRootNorHiddenNorUntypedNorOversized) {
  for (const char* path : {"../secret.txt", "%2e%2e/secret.txt", "%2E%2E%2Fsecret.txt", "vendor/../../secret.txt",
                           "vendor/%2e%2e/%2e%2e/secret.txt", "..%2fsecret.txt", "/etc/passwd", "%2fetc%2fpasswd",
                           "vendor//lib/lib.css", "./app.js", "vendor\\lib\\lib.css", "app.js%00.txt", "%zz",
                           ".hidden.js", "out.txt", "data.bin", "big.js", "missing.js", "vendor"}) {
    const HttpResponse r = get(path);
    EXPECT_EQ(r.result(), http::status::not_found) << path;
    EXPECT_EQ(r.body().find("outside"), std::string::npos) << path;
    EXPECT_EQ(r["X-Content-Type-Options"], "nosniff") << path;
  }
  EXPECT_EQ(get("alias.js").result(), http::status::ok) << "a link that stays inside web_root";
  EXPECT_EQ(get(std::string(kMaxWebPathBytes + 1, 'a')).result(), http::status::not_found);
  EXPECT_EQ(get("a/b/c/d/e/f/g/h/i.js").result(), http::status::not_found);
}

TEST_F(WebFilesTest, WithoutARootThePageIsOff) {
  const HttpResponse r = WebFiles({}).serve("", {});
  EXPECT_EQ(r.result(), http::status::not_found);
  EXPECT_NE(r.body().find("web map is off"), std::string::npos) << r.body();
  EXPECT_EQ(WebFiles(scratch / "missing").serve("", {}).result(), http::status::not_found);
}

TEST_F(WebFilesTest, AConfiguredRootMustHoldTheIndex) {
  EXPECT_TRUE(check_web_root(root).ok());
  EXPECT_FALSE(check_web_root(scratch).ok());
  EXPECT_FALSE(check_web_root(root / "app.js").ok());
  EXPECT_FALSE(check_web_root(scratch / "missing").ok());
}

TEST(WebRelativePath, FoldersNameTheirIndex) {
  EXPECT_EQ(web_relative_path(""), fs::path("index.html"));
  EXPECT_EQ(web_relative_path("vendor/"), fs::path("vendor/index.html"));
  EXPECT_EQ(web_relative_path("vendor/uplot/uPlot.esm.js"), fs::path("vendor/uplot/uPlot.esm.js"));
  EXPECT_FALSE(web_relative_path("a b.js").has_value());
  EXPECT_FALSE(web_content_type("x.exe").has_value());
}

}  // namespace
}  // namespace vlp::server
