// vlp-admin, the binary, against vlp-server, the binary, on port 0 with a
// temporary database: what an operator types, and the exit codes scripts
// rely on.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "recording/map_file.h"
#include "tests/admin/admin_processes.h"

namespace {

using ::testing::HasSubstr;
using ::testing::ContainsRegex;
using vlp::admin::testing::AdminRun;
using vlp::admin::testing::plain_tcp;
using vlp::admin::testing::ServerProcess;
using vlp::admin::testing::test_certificate_file;
using vlp::admin::testing::TempDir;
using vlp::admin::testing::admin;
using vlp::admin::testing::slurp;

const std::string kData = VLP_TEST_DATA_DIR;
const std::string kBootstrapToken = "e2e-bootstrap-admin-token";


class AdminEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_GT(server_.port(), 0) << "vlp-server did not report its port; see its log in " << dir_.path();
    ASSERT_FALSE(server_.admin_credential().empty()) << server_.last_make().err;
  }

  AdminRun run(std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server_.address(), "--token", server_.admin_credential(), "--timeout-s", "10"});
    return admin(dir_.path(), std::move(args));
  }

  TempDir dir_{"vlp-admin-e2e-"};
  ServerProcess server_{dir_.path(), kBootstrapToken};
};

TEST_F(AdminEndToEnd, UploadListDownloadDelete) {
  AdminRun r = run({"map", "upload", kData + "/lab-a.json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "uploaded map of 'lab-a': version 1, 3 LEDs\n");

  r = run({"map", "upload", kData + "/lab-a.json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("version 2"));

  r = run({"map", "list"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("BUILDING"));
  EXPECT_THAT(r.out, ContainsRegex("lab-a +2 +3 +[0-9]{4}-[0-9]{2}-[0-9]{2}T"));

  const std::filesystem::path downloaded = dir_.path() / "downloaded.json";
  r = run({"map", "download", "lab-a", "-o", downloaded.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  vlp::Expected<vlp::LedMap> original = vlp::read_map_file(kData + "/lab-a.json");
  vlp::Expected<vlp::LedMap> back = vlp::read_map_file(downloaded);
  ASSERT_TRUE(original.ok() && back.ok());
  ASSERT_EQ(back->leds.size(), original->leds.size());
  for (std::size_t i = 0; i < original->leds.size(); ++i) {
    EXPECT_EQ(back->leds[i].id, original->leds[i].id);
    EXPECT_EQ(back->leds[i].frequency_hz, original->leds[i].frequency_hz);
    EXPECT_EQ(back->leds[i].position_m, original->leds[i].position_m);
    EXPECT_EQ(back->leds[i].diameter_m, original->leds[i].diameter_m);
  }

  r = run({"map", "delete", "lab-a"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"map", "download", "lab-a"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_MAP_NOT_FOUND"));
  r = run({"map", "delete", "lab-a"});
  EXPECT_EQ(r.code, 4);
}

TEST_F(AdminEndToEnd, ServerAndTokenFromTheEnvironment) {
  AdminRun r = admin(dir_.path(), {"map", "upload", kData + "/lab-a.json"},
                     {"VLP_SERVER=" + server_.address(), "VLP_ADMIN_TOKEN=" + server_.admin_credential()});
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(AdminEndToEnd, WrongTokenIsRefused) {
  AdminRun r = admin(dir_.path(), {"--server", server_.address(), "--token", "guess", "map", "list"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_AUTHENTICATION_FAILED"));
  r = admin(dir_.path(), {"--server", server_.address(), "map", "list"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("VLP_ADMIN_TOKEN"));
}

TEST_F(AdminEndToEnd, BadMapFilesAreExitFiveAndNothingIsStored) {
  for (const char* file : {"duplicate-ids.json", "missing-field.json"}) {
    AdminRun r = run({"map", "upload", kData + "/" + file});
    EXPECT_EQ(r.code, 5) << file;
    EXPECT_THAT(r.err, HasSubstr(file));
  }
  AdminRun r = run({"map", "download", "lab-a"});
  EXPECT_EQ(r.code, 4);
}

TEST_F(AdminEndToEnd, SessionsAndStats) {
  AdminRun r = run({"stats"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("uptime"));
  EXPECT_THAT(r.out, HasSubstr("frames received"));
  r = run({"sessions"});
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(AdminEndToEnd, AStoppedServerIsExitThree) {
  const std::string address = server_.address();
  server_.stop();
  AdminRun r = admin(dir_.path(), {"--server", address, "--token", server_.admin_credential(), "--timeout-s", "2", "map", "list"});
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("connection failed"));
}

// The server speaks TLS (ServerProcess's default); vlp-admin verifies it.
TEST_F(AdminEndToEnd, TheServersCertificateIsVerifiedAndARejectedOneIsNamed) {
  const std::vector<std::string> list = {"--server", server_.address(), "--token", server_.admin_credential(),
                                         "--timeout-s", "5", "map", "list"};
  AdminRun r = admin(dir_.path(), list);  // the test CA (admin()'s default environment)
  EXPECT_EQ(r.code, 0) << r.err;
  // No CA and no --plain: a usage error that says what to give.
  r = admin(dir_.path(), list, {"VLP_CA_FILE="});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--ca-file"));
  // Another CA: the certificate is rejected, with the reason.
  r = admin(dir_.path(), list, {"VLP_CA_FILE=" + test_certificate_file("other-ca.pem")});
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("certificate rejected"));
  EXPECT_THAT(r.err, HasSubstr("unable to get local issuer certificate"));
  // The right CA, another name.
  std::vector<std::string> named = list;
  named.insert(named.begin(), {"--server-name", "vlp.example.org"});
  r = admin(dir_.path(), named);
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("hostname mismatch (expected 'vlp.example.org')"));
  // Plain TCP against TLS: refused by the server's handshake.
  r = admin(dir_.path(), list, {"VLP_PLAIN=1"});
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("connection failed"));
}

// A server configured for plain TCP: vlp-admin needs --plain, and says so.
TEST(AdminPlainTcp, APlainServerNeedsPlainOnTheClient) {
  TempDir dir("vlp-admin-e2e-plain-");
  ServerProcess server(dir.path(), kBootstrapToken, plain_tcp());
  ASSERT_GT(server.port(), 0) << "see " << dir.path();
  ASSERT_FALSE(server.admin_credential().empty()) << server.last_make().err;
  EXPECT_THAT(slurp(dir.path() / "server.log"), HasSubstr("PLAIN TCP"));
  const std::vector<std::string> list = {"--server", server.address(), "--token", server.admin_credential(),
                                         "--timeout-s", "5", "map", "list"};
  AdminRun r = admin(dir.path(), list, {"VLP_PLAIN=1"});
  EXPECT_EQ(r.code, 0) << r.err;
  r = admin(dir.path(), list);  // TLS with the test CA
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("TLS failed"));
  EXPECT_THAT(r.err, HasSubstr("plain-TCP server"));
}

}  // namespace
