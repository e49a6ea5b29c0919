// Credentials over loopback: the server library on 127.0.0.1 port 0 with a
// temporary store, and a raw protocol client. One test per rule of
// docs/server.md "Credentials": a robot credential joins its building only,
// bad or missing credentials are AUTHENTICATION_FAILED, the bootstrap token
// only manages credentials, roles limit admin requests, a revoked
// credential ends its live sessions (revoked here and by another process),
// the legacy shared robot token only when configured. Waits have generous
// deadlines; nothing asserts on speed.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/system/raw_client.h"
#include "tests/system/simulated_run.h"
#include "tests/system/test_credentials.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
using proto::MessageType;
using ::testing::HasSubstr;

constexpr const char* kBootstrap = "credentials-test-bootstrap-token";
constexpr const char* kShared = "credentials-test-shared-robot-token";

// The next message, parsed, if it is of `type`.
template <typename M>
std::optional<M> next(testing::RawClient& c, MessageType type, std::chrono::milliseconds timeout = 10s) {
  auto r = c.read(timeout);
  if (!r || r->type != type) return std::nullopt;
  return testing::parse_as<M>(*r);
}

class CredentialsSystemTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::filesystem::path(testing::temp_dir("vlp-credentials-system-", "suite"));
    auto recording = testing::simulated_moving_run(*root_ / "recording", 5);
    ASSERT_TRUE(recording.ok()) << recording.error().message;
    recording_ = new Recording(std::move(*recording));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*root_);
    delete recording_;
    delete root_;
  }

  void start(const std::string& shared_robot_token = "") {
    const auto dir = testing::temp_dir("vlp-credentials-system-", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir);
    auto opened = storage::MapStore::open(dir / "maps.db");
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_ = std::move(*opened);
    ASSERT_TRUE(store_->put_map(*recording_->map).ok());
    LedMap other = *recording_->map;
    other.building = "lab-b";
    ASSERT_TRUE(store_->put_map(other).ok());
    db_path_ = dir / "maps.db";
    server::ServerConfig config;
    // Plain TCP, chosen explicitly: these cases are about the wire protocol;
    // TLS has its own (tls_system_test.cpp).
    config.transport = transport::Kind::kPlain;
    config.listen_address = "127.0.0.1";
    config.port = 0;
    config.data_dir = dir.string();
    config.admin_token = kBootstrap;
    config.robot_token = shared_robot_token;
    config.worker_threads = 2;
    config.log_level = "warn";
    server_ = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(store_),
                                               std::make_shared<server::StoreCredentialSource>(store_));
    ASSERT_TRUE(server_->start().ok());
  }
  void TearDown() override {
    if (server_) {
      server_->request_stop();
      server_->wait();
    }
  }

  std::string building() const { return recording_->meta.building; }

  testing::TestCredential add(const std::string& name, auth::Role role, const std::string& building) {
    testing::TestCredential c = testing::make_test_credential(name, role, building);
    testing::store_credential(*store_, c);
    return c;
  }

  v1::Hello hello(const std::string& credentials, const std::string& building,
                  v1::SessionMode mode = v1::SESSION_MODE_POSITIONING) const {
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id("robot-1");
    h.set_building(building);
    h.set_credentials(credentials);
    h.set_mode(mode);
    *h.mutable_camera() = proto::ToProto(recording_->meta.camera);
    *h.mutable_mount() = proto::ToProto(recording_->meta.mount);
    return h;
  }

  // Sends a Hello; returns the client and the HelloReply's code (and message).
  std::unique_ptr<testing::RawClient> greet(const v1::Hello& h, v1::ResultCode* code, std::string* message = nullptr) {
    auto c = std::make_unique<testing::RawClient>(server_->port());
    EXPECT_TRUE(c->send(MessageType::kHello, h));
    auto reply = next<v1::HelloReply>(*c, MessageType::kHelloReply);
    *code = reply ? reply->result() : v1::RESULT_CODE_UNSPECIFIED;
    if (message) *message = reply ? reply->message() : "no HelloReply";
    return c;
  }

  v1::AdminReply admin(const std::string& credentials, v1::AdminRequest request) {
    testing::RawClient c(server_->port());
    request.set_request_id(7);
    request.set_credentials(credentials);
    EXPECT_TRUE(c.send(MessageType::kAdminRequest, request));
    auto reply = next<v1::AdminReply>(c, MessageType::kAdminReply);
    EXPECT_TRUE(reply);
    return reply ? *reply : v1::AdminReply();
  }

  static v1::AdminRequest map_list() {
    v1::AdminRequest r;
    r.mutable_map_list();
    return r;
  }

  static inline std::filesystem::path* root_ = nullptr;
  static inline Recording* recording_ = nullptr;
  std::shared_ptr<storage::MapStore> store_;
  std::filesystem::path db_path_;
  std::unique_ptr<server::Server> server_;
};

TEST_F(CredentialsSystemTest, ARobotCredentialJoinsItsBuildingAndNoOther) {
  start();
  const auto robot = add("robots-a", auth::Role::kRobot, building());
  v1::ResultCode code;
  std::string message;
  auto joined = greet(hello(robot.token, building()), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_OK) << message;
  auto refused = greet(hello(robot.token, "lab-b"), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_PERMISSION_DENIED) << message;
  EXPECT_THAT(message, HasSubstr("'lab-b'"));
  EXPECT_TRUE(refused->wait_closed(10s));
  // A robot credential is no surveyor's.
  greet(hello(robot.token, building(), v1::SESSION_MODE_SURVEY), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_PERMISSION_DENIED) << message;
  const auto surveyor = add("survey-b", auth::Role::kSurveyor, "lab-b");
  greet(hello(surveyor.token, "lab-b", v1::SESSION_MODE_SURVEY), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_OK) << message;
}

TEST_F(CredentialsSystemTest, WrongMissingAndUnknownCredentialsAreAuthenticationFailed) {
  start();
  const auto robot = add("robots-a", auth::Role::kRobot, building());
  std::string wrong = robot.token;
  wrong.back() = wrong.back() == 'A' ? 'B' : 'A';
  for (const std::string& bad : {wrong, std::string(), std::string("guess"), std::string(kShared)}) {
    v1::ResultCode code;
    std::string message;
    auto c = greet(hello(bad, building()), &code, &message);
    EXPECT_EQ(code, v1::RESULT_CODE_AUTHENTICATION_FAILED) << "'" << bad << "': " << message;
    EXPECT_TRUE(c->wait_closed(10s));
  }
  EXPECT_EQ(admin("guess", map_list()).result(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
}

TEST_F(CredentialsSystemTest, TheBootstrapTokenOnlyMakesListsAndRevokesCredentials) {
  start();
  v1::AdminRequest make;
  make.mutable_credential_make()->set_name("operator");
  make.mutable_credential_make()->set_role("server-admin");
  const v1::AdminReply made = admin(kBootstrap, make);
  ASSERT_EQ(made.result(), v1::RESULT_CODE_OK) << made.message();
  const std::string token = made.credential_made().token();
  EXPECT_EQ(made.credential_made().credential().name(), "operator");
  EXPECT_EQ(made.credential_made().credential().key_id(), token.substr(5, 16));

  const v1::AdminReply listed = admin(kBootstrap, [] {
    v1::AdminRequest r;
    r.mutable_credential_list();
    return r;
  }());
  ASSERT_EQ(listed.result(), v1::RESULT_CODE_OK) << listed.message();
  ASSERT_EQ(listed.credential_list().credentials_size(), 1);
  EXPECT_THAT(listed.DebugString(), ::testing::Not(HasSubstr(token.substr(22)))) << "no secret in a listing";

  const v1::AdminReply denied = admin(kBootstrap, map_list());
  EXPECT_EQ(denied.result(), v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_THAT(denied.message(), HasSubstr("only make, list and revoke"));
  EXPECT_EQ(admin(token, map_list()).result(), v1::RESULT_CODE_OK) << "the credential it made does the rest";
  v1::ResultCode code;
  greet(hello(kBootstrap, building()), &code);
  EXPECT_EQ(code, v1::RESULT_CODE_PERMISSION_DENIED);

  // Bad requests have clear codes: a name in use, an unknown role, a scope the role cannot have.
  EXPECT_EQ(admin(kBootstrap, make).result(), v1::RESULT_CODE_INVALID_VALUE);
  v1::AdminRequest bad = make;
  bad.mutable_credential_make()->set_name("other");
  bad.mutable_credential_make()->set_role("root");
  EXPECT_EQ(admin(kBootstrap, bad).result(), v1::RESULT_CODE_INVALID_VALUE);
  bad.mutable_credential_make()->set_role("robot");  // needs a building
  EXPECT_THAT(admin(kBootstrap, bad).message(), HasSubstr("needs a building"));
  bad.mutable_credential_make()->set_name(std::string(65, 'n'));
  EXPECT_EQ(admin(kBootstrap, bad).result(), v1::RESULT_CODE_INVALID_VALUE);
}

TEST_F(CredentialsSystemTest, AdminRolesAndBuildingsLimitRequests) {
  start();
  const auto reader = add("reader-a", auth::Role::kReadOnly, building());
  const auto writer = add("writer-b", auth::Role::kMapWriter, "lab-b");
  const auto robot = add("robots-a", auth::Role::kRobot, building());
  const v1::AdminReply listed = admin(reader.token, map_list());
  ASSERT_EQ(listed.result(), v1::RESULT_CODE_OK) << listed.message();
  ASSERT_EQ(listed.map_list().maps_size(), 1) << "a credential of one building lists only it";
  EXPECT_EQ(listed.map_list().maps(0).building(), building());

  v1::AdminRequest put;
  *put.mutable_map_put()->mutable_map() = proto::ToProto(*recording_->map);
  EXPECT_EQ(admin(reader.token, put).result(), v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_EQ(admin(writer.token, put).result(), v1::RESULT_CODE_PERMISSION_DENIED) << "another building's map";
  put.mutable_map_put()->mutable_map()->set_building("lab-b");
  EXPECT_EQ(admin(writer.token, put).result(), v1::RESULT_CODE_OK);
  EXPECT_EQ(admin(robot.token, map_list()).result(), v1::RESULT_CODE_PERMISSION_DENIED);
  v1::AdminRequest make;
  make.mutable_credential_make()->set_name("sneaky");
  make.mutable_credential_make()->set_role("server-admin");
  EXPECT_EQ(admin(writer.token, make).result(), v1::RESULT_CODE_PERMISSION_DENIED);
}

TEST_F(CredentialsSystemTest, RevokingACredentialEndsItsLiveSessionsAndRefusesItsNextHello) {
  start();
  const auto robot = add("robots-a", auth::Role::kRobot, building());
  const auto other = add("robots-a-spare", auth::Role::kRobot, building());
  v1::ResultCode code;
  auto session = greet(hello(robot.token, building()), &code);
  ASSERT_EQ(code, v1::RESULT_CODE_OK);
  auto bystander = greet(hello(other.token, building()), &code);
  ASSERT_EQ(code, v1::RESULT_CODE_OK);

  v1::AdminRequest revoke;
  revoke.mutable_credential_revoke()->set_name("robots-a");
  const v1::AdminReply revoked = admin(kBootstrap, revoke);
  ASSERT_EQ(revoked.result(), v1::RESULT_CODE_OK) << revoked.message();
  EXPECT_GT(revoked.credential().revoked_unix_ns(), 0);

  auto error = next<v1::Error>(*session, MessageType::kError, 5s);
  ASSERT_TRUE(error) << "the revoked session got no Error";
  EXPECT_EQ(error->code(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
  EXPECT_TRUE(error->fatal());
  EXPECT_THAT(error->message(), HasSubstr("'robots-a' has been revoked"));
  EXPECT_TRUE(session->wait_closed(5s));

  std::string message;
  greet(hello(robot.token, building()), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_AUTHENTICATION_FAILED);
  EXPECT_THAT(message, HasSubstr("revoked"));
  // Another credential's session goes on.
  v1::Ping ping;
  ping.set_nonce(1);
  ASSERT_TRUE(bystander->send(MessageType::kPing, ping));
  EXPECT_TRUE(next<v1::Pong>(*bystander, MessageType::kPong));
}

TEST_F(CredentialsSystemTest, ARevocationByAnotherProcessEndsTheSessionToo) {
  start();
  const auto robot = add("robots-a", auth::Role::kRobot, building());
  v1::ResultCode code;
  auto session = greet(hello(robot.token, building()), &code);
  ASSERT_EQ(code, v1::RESULT_CODE_OK);
  // Another connection to the same file, as a second server or vlp-admin elsewhere would.
  auto elsewhere = storage::MapStore::open(db_path_);
  ASSERT_TRUE(elsewhere.ok()) << elsewhere.error().message;
  ASSERT_TRUE((*elsewhere)->revoke_credential("robots-a").ok());
  auto error = next<v1::Error>(*session, MessageType::kError, 10s);
  ASSERT_TRUE(error) << "no Error within the revocation poll";
  EXPECT_EQ(error->code(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
  EXPECT_TRUE(session->wait_closed(5s));
}

TEST_F(CredentialsSystemTest, TheSharedRobotTokenWorksOnlyWhenConfigured) {
  start(kShared);
  v1::ResultCode code;
  std::string message;
  greet(hello(kShared, "lab-b"), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_OK) << message;
  greet(hello(kShared, building()), &code, &message);
  EXPECT_EQ(code, v1::RESULT_CODE_OK) << message;
  EXPECT_EQ(admin(kShared, map_list()).result(), v1::RESULT_CODE_PERMISSION_DENIED);
}

}  // namespace
}  // namespace vlp
