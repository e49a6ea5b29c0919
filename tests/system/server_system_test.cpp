// vlp-server over loopback with a raw protocol client: the server library on
// 127.0.0.1 port 0 with a temporary SQLite map database holding a simulated
// building's map. Every bad-input test asserts the specific ResultCode while a
// second, well-behaved robot connection keeps getting its frames answered
// (the fixture checks it before and after each test). Also: a real Position
// for a simulated crop and the HTTP API's view of it, a map upload while a
// robot streams, Ping -> Pong, graceful shutdown with frames in flight and
// the idle timeout. Waits have generous deadlines; nothing asserts on speed.

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"
#include "proto/conversions.h"
#include "proto/framing.h"
#include "proto/result_codes.h"
#include "recording/recording_reader.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/system/http_client.h"
#include "tests/system/raw_client.h"
#include "tests/system/simulated_run.h"
#include "tests/system/test_credentials.h"
#include "tests/system/test_tls.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
namespace asio = boost::asio;
using proto::MessageType;

constexpr int kFrames = 30;  // 1 s of the moving scenario at 30 Hz
constexpr const char* kAdminToken = "system-test-bootstrap-admin";  // makes credentials only

std::filesystem::path temp_dir(const std::string& name) { return testing::temp_dir("vlp-server-system-", name); }

using testing::describe;
using testing::expect_error;
using testing::expect_frame_error;
using testing::parse_as;
using testing::RawClient;
using testing::Received;
using testing::tls_client;

class ServerSystemTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::filesystem::path(temp_dir("suite"));
    auto recording = testing::simulated_moving_run(*root_ / "recording", kFrames);
    ASSERT_TRUE(recording.ok()) << recording.error().message;
    ASSERT_TRUE(recording->map);
    recording_ = new Recording(std::move(*recording));
    robot_credential_ = new testing::TestCredential(
        testing::make_test_credential("robots", auth::Role::kRobot, recording_->meta.building));
    nowhere_credential_ = new testing::TestCredential(
        testing::make_test_credential("robots-nowhere", auth::Role::kRobot, "no-such-building"));
    admin_credential_ = new testing::TestCredential(
        testing::make_test_credential("operator", auth::Role::kServerAdmin, ""));
    reader_credential_ = new testing::TestCredential(
        testing::make_test_credential("reader", auth::Role::kReadOnly, recording_->meta.building));
    server_ = start_server(*root_ / "server", 2000).release();
  }
  static void TearDownTestSuite() {
    if (server_) {
      server_->request_stop();
      server_->wait();
      delete server_;
    }
    std::filesystem::remove_all(*root_);
    delete recording_;
    delete root_;
    delete robot_credential_;
    delete nowhere_credential_;
    delete admin_credential_;
    delete reader_credential_;
  }

  // The store of a test's server: the map, and the suite's credentials.
  static std::shared_ptr<storage::MapStore> open_store(const std::filesystem::path& dir) {
    std::filesystem::create_directories(dir);
    auto store = storage::MapStore::open(dir / "maps.db");
    EXPECT_TRUE(store.ok()) << store.error().message;
    if (!store.ok()) return nullptr;
    for (const testing::TestCredential* c :
         {robot_credential_, nowhere_credential_, admin_credential_, reader_credential_}) {
      testing::store_credential(**store, *c);
    }
    return std::move(*store);
  }

  // A server on 127.0.0.1, any port, over a fresh database holding the map.
  static std::unique_ptr<server::Server> start_server(const std::filesystem::path& dir, std::uint32_t idle_ms,
                                                      std::uint32_t hint_radius_mm = 3000) {
    std::shared_ptr<storage::MapStore> store = open_store(dir);
    if (!store) return nullptr;
    auto put = store->put_map(*recording_->map);
    EXPECT_TRUE(put.ok()) << put.error().message;
    server::ServerConfig config;
    config.listen_address = "127.0.0.1";
    config.port = 0;
    config.data_dir = dir.string();
    config.admin_token = kAdminToken;
    config.worker_threads = 2;
    config.log_level = "warn";
    config.limits.idle_timeout_ms = idle_ms;
    config.message_timeout_ms = 2000;
    config.hint_radius_mm = hint_radius_mm;
    config.http_enabled = true;  // the JSON API's view of the same robots
    config.http_address = "127.0.0.1";
    config.http_port = 0;
    testing::use_test_tls(config);  // robots as deployed: TLS 1.3
    auto s = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(store),
                                              std::make_shared<server::StoreCredentialSource>(store));
    const Status started = s->start();
    EXPECT_TRUE(started.ok()) << started.error().message;
    return started.ok() ? std::move(s) : nullptr;
  }

  static v1::Hello hello(const std::string& robot_id, const std::string& building) {
    v1::Hello h;
    h.set_protocol_version(1);
    h.set_robot_id(robot_id);
    h.set_building(building);
    *h.mutable_camera() = proto::ToProto(recording_->meta.camera);
    *h.mutable_mount() = proto::ToProto(recording_->meta.mount);
    h.set_sync_policy(v1::SYNC_POLICY_INTERPOLATE);
    h.set_credentials(building == "no-such-building" ? nowhere_credential_->token : robot_credential_->token);
    return h;
  }

  // Connects and handshakes; the HelloReply must be OK.
  static std::unique_ptr<RawClient> robot(std::uint16_t port, const std::string& robot_id,
                                          v1::HelloReply* reply_out = nullptr, int receive_buffer_bytes = 0) {
    auto client = std::make_unique<RawClient>(port, tls_client(receive_buffer_bytes));
    EXPECT_TRUE(client->connected());
    EXPECT_TRUE(client->send(MessageType::kHello, hello(robot_id, recording_->meta.building)));
    const auto r = client->read();
    EXPECT_TRUE(r && r->type == MessageType::kHelloReply) << describe(r);
    if (!r || r->type != MessageType::kHelloReply) return nullptr;
    const auto reply = parse_as<v1::HelloReply>(*r);
    EXPECT_TRUE(reply);
    EXPECT_EQ(reply->result(), v1::RESULT_CODE_OK) << reply->message();
    if (reply_out) *reply_out = *reply;
    return client;
  }

  static v1::Yaw yaw(TimeNs t_ns, double yaw_rad) {
    v1::Yaw y;
    y.set_t_ns(t_ns);
    y.set_yaw_rad(yaw_rad);
    y.set_source(v1::YAW_SOURCE_IMU);
    return y;
  }

  static v1::Frame empty_frame(std::uint64_t frame_id, TimeNs t_ns) {
    v1::Frame f;
    f.set_frame_id(frame_id);
    f.set_t_ns(t_ns);
    f.set_sensor_width_px(static_cast<std::uint32_t>(recording_->meta.camera.width_px));
    f.set_sensor_height_px(static_cast<std::uint32_t>(recording_->meta.camera.height_px));
    return f;
  }

  // A valid frame (no light: yaw around it, no crops) must be answered with
  // a Position or NoFix carrying its id.
  struct Streamer {
    std::uint64_t next_id = 1;
    TimeNs t_ns = 1'000'000'000;
  };
  static ::testing::AssertionResult served(RawClient& client, Streamer& s) {
    const std::uint64_t id = s.next_id++;
    const TimeNs t = s.t_ns;
    s.t_ns += 100'000'000;
    client.send(MessageType::kYaw, yaw(t - 1'000'000, 0.1));
    client.send(MessageType::kYaw, yaw(t + 40'000'000, 0.1));
    client.send(MessageType::kFrame, empty_frame(id, t));
    const auto r = client.read();
    if (!r) return ::testing::AssertionFailure() << "no answer to frame " << id << ": " << describe(r);
    if (r->type == MessageType::kNoFix) {
      const auto n = parse_as<v1::NoFix>(*r);
      if (n && n->frame_id() == id) return ::testing::AssertionSuccess();
    } else if (r->type == MessageType::kPosition) {
      const auto p = parse_as<v1::Position>(*r);
      if (p && p->frame_id() == id) return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "frame " << id << " answered with " << describe(r);
  }

  void SetUp() override {
    ASSERT_TRUE(server_);
    good_ = robot(server_->port(), "well-behaved-robot");
    ASSERT_TRUE(good_);
    ASSERT_TRUE(served(*good_, good_stream_));
  }
  void TearDown() override {
    if (good_) {
      EXPECT_TRUE(served(*good_, good_stream_)) << "the other robot is still served after the bad input";
      EXPECT_TRUE(served(*good_, good_stream_));
    }
  }

  // The crops of the recording's frame group starting at frames[index].
  static v1::Frame recording_frame(std::size_t index, std::uint64_t frame_id) {
    const Recording& rec = *recording_;
    const TimeNs t_ns = rec.frames[index].t_ns;
    v1::Frame f = empty_frame(frame_id, t_ns);
    EXPECT_TRUE(testing::add_recording_crops(rec, index, f)) << "the recording's crops cannot be read";
    return f;
  }

  // First index of each frame group (crops of one camera frame).
  static std::vector<std::size_t> frame_groups() {
    std::vector<std::size_t> groups;
    const auto& frames = recording_->frames;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (i == 0 || frames[i].t_ns != frames[i - 1].t_ns) groups.push_back(i);
    }
    return groups;
  }

  // Streams the recording's yaw up to `until_ns` (from *next_yaw on).
  static void send_yaw_until(RawClient& client, std::size_t* next_yaw, TimeNs until_ns) {
    const auto& rows = recording_->yaw;
    while (*next_yaw < rows.size() && rows[*next_yaw].t_ns <= until_ns) {
      client.send(MessageType::kYaw, yaw(rows[*next_yaw].t_ns, rows[*next_yaw].yaw_rad));
      ++*next_yaw;
    }
  }

  // Streams the first `groups` frame groups of the recording with their
  // yaw, ids from first_id + 1; every frame must be answered. The positions.
  static std::vector<v1::Position> stream_positions(RawClient& client, std::size_t groups, std::uint64_t first_id) {
    std::vector<v1::Position> positions;
    const std::vector<std::size_t> starts = frame_groups();
    EXPECT_GE(starts.size(), std::min<std::size_t>(groups, 3));
    std::size_t next_yaw = 0;
    std::uint64_t id = first_id;
    for (std::size_t k = 0; k < starts.size() && k < groups; ++k) {
      const TimeNs t_ns = recording_->frames[starts[k]].t_ns;
      send_yaw_until(client, &next_yaw, t_ns + 100'000'000);
      EXPECT_TRUE(client.send(MessageType::kFrame, recording_frame(starts[k], ++id)));
      const auto r = client.read();
      EXPECT_TRUE(r && (r->type == MessageType::kPosition || r->type == MessageType::kNoFix)) << describe(r);
      if (!r) break;
      if (r->type != MessageType::kPosition) continue;
      const auto p = parse_as<v1::Position>(*r);
      EXPECT_TRUE(p);
      if (!p) continue;
      EXPECT_EQ(p->frame_id(), id);
      EXPECT_EQ(p->t_ns(), t_ns);
      positions.push_back(*p);
    }
    return positions;
  }

  // Truth at t_ns, linearly interpolated.
  static std::optional<PoseRow> truth_at(TimeNs t_ns) {
    const auto& truth = recording_->truth;
    for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
      if (truth[i].t_ns <= t_ns && t_ns <= truth[i + 1].t_ns) {
        const double span = static_cast<double>(truth[i + 1].t_ns - truth[i].t_ns);
        const double a = span > 0 ? static_cast<double>(t_ns - truth[i].t_ns) / span : 0.0;
        PoseRow p = truth[i];
        p.x_m += a * (truth[i + 1].x_m - truth[i].x_m);
        p.y_m += a * (truth[i + 1].y_m - truth[i].y_m);
        return p;
      }
    }
    if (!truth.empty() && truth.front().t_ns == t_ns) return truth.front();
    return std::nullopt;
  }

  static inline std::filesystem::path* root_ = nullptr;
  static inline Recording* recording_ = nullptr;
  static inline server::Server* server_ = nullptr;
  static inline testing::TestCredential* robot_credential_ = nullptr;
  static inline testing::TestCredential* nowhere_credential_ = nullptr;
  static inline testing::TestCredential* admin_credential_ = nullptr;
  static inline testing::TestCredential* reader_credential_ = nullptr;  // the HTTP API's
  std::unique_ptr<RawClient> good_;
  Streamer good_stream_;
};

// ---- framing: fatal, the connection closes ----------------------------------

TEST_F(ServerSystemTest, TruncatedFrameIsRefusedAndClosed) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  auto header = proto::encode_header(MessageType::kPing, 100);
  std::vector<std::uint8_t> bytes(header.begin(), header.end());
  bytes.resize(bytes.size() + 10, 0x08);  // 10 of the promised 100 bytes
  ASSERT_TRUE(bad.send_bytes(bytes));
  bad.shutdown_send();
  EXPECT_TRUE(expect_error(bad, v1::RESULT_CODE_TRUNCATED_MESSAGE, true));
  EXPECT_TRUE(bad.wait_closed());
}

TEST_F(ServerSystemTest, LengthOverTheLimitIsMessageTooLarge) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  // The default limit is 4 MiB; promise one byte more and send nothing else.
  auto header = proto::encode_header(MessageType::kFrame, (4u << 20) + 1);
  ASSERT_TRUE(bad.send_bytes({header.begin(), header.end()}));
  EXPECT_TRUE(expect_error(bad, v1::RESULT_CODE_MESSAGE_TOO_LARGE, true));
  EXPECT_TRUE(bad.wait_closed());
}

TEST_F(ServerSystemTest, WrongMagicIsBadMagic) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  ASSERT_TRUE(bad.send_bytes({'X', 'L', 1, 10, 0, 0, 0, 0}));
  EXPECT_TRUE(expect_error(bad, v1::RESULT_CODE_BAD_MAGIC, true));
  EXPECT_TRUE(bad.wait_closed());
}

TEST_F(ServerSystemTest, WrongVersionIsUnsupportedVersion) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  ASSERT_TRUE(bad.send_bytes({'V', 'L', 2, 10, 0, 0, 0, 0}));
  EXPECT_TRUE(expect_error(bad, v1::RESULT_CODE_UNSUPPORTED_VERSION, true));
  EXPECT_TRUE(bad.wait_closed());
}

TEST_F(ServerSystemTest, UnknownMessageTypeIsRefused) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  ASSERT_TRUE(bad.send_bytes({'V', 'L', 1, 99, 0, 0, 0, 0}));
  EXPECT_TRUE(expect_error(bad, v1::RESULT_CODE_UNKNOWN_MESSAGE_TYPE, true));
  EXPECT_TRUE(bad.wait_closed());
}

// ---- session rules ------------------------------------------------------------

TEST_F(ServerSystemTest, MalformedBodyIsRefusedAndTheSessionGoesOn) {
  auto bad = robot(server_->port(), "malformed-robot");
  ASSERT_TRUE(bad);
  ASSERT_TRUE(bad->send_raw(MessageType::kFrame, std::string("\xff\xff\xff\xff\xff\xff", 6)));
  EXPECT_TRUE(expect_error(*bad, v1::RESULT_CODE_MALFORMED_MESSAGE, false));
  Streamer s;
  EXPECT_TRUE(served(*bad, s)) << "the session goes on after a malformed body";
}

TEST_F(ServerSystemTest, UnknownBuildingIsRefusedInHelloReply) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  ASSERT_TRUE(bad.send(MessageType::kHello, hello("lost-robot", "no-such-building")));
  const auto r = bad.read();
  ASSERT_TRUE(r && r->type == MessageType::kHelloReply) << describe(r);
  const auto reply = parse_as<v1::HelloReply>(*r);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->result(), v1::RESULT_CODE_UNKNOWN_BUILDING) << reply->message();
  EXPECT_TRUE(bad.wait_closed());
}

TEST_F(ServerSystemTest, FrameBeforeHandshakeIsHandshakeRequired) {
  RawClient bad(server_->port(), tls_client());
  ASSERT_TRUE(bad.connected());
  ASSERT_TRUE(bad.send(MessageType::kFrame, empty_frame(1, 1'000'000'000)));
  EXPECT_TRUE(expect_error(bad, v1::RESULT_CODE_HANDSHAKE_REQUIRED, false));
  // Not fatal: a Hello afterwards is accepted.
  ASSERT_TRUE(bad.send(MessageType::kHello, hello("late-robot", recording_->meta.building)));
  const auto r = bad.read();
  ASSERT_TRUE(r && r->type == MessageType::kHelloReply) << describe(r);
  EXPECT_EQ(parse_as<v1::HelloReply>(*r)->result(), v1::RESULT_CODE_OK);
}

TEST_F(ServerSystemTest, CorruptPngCropIsBadImage) {
  auto bad = robot(server_->port(), "corrupt-png-robot");
  ASSERT_TRUE(bad);
  v1::Frame f = empty_frame(7, 2'000'000'000);
  v1::Crop* c = f.add_crops();
  c->set_roi_x(10);
  c->set_roi_y(10);
  c->set_width_px(16);
  c->set_height_px(16);
  c->set_encoding(v1::IMAGE_ENCODING_PNG);
  c->set_data("this is not a PNG file at all, just some text");
  ASSERT_TRUE(bad->send(MessageType::kFrame, f));
  EXPECT_TRUE(expect_frame_error(*bad, v1::RESULT_CODE_BAD_IMAGE, false, 7));
}

TEST_F(ServerSystemTest, PngWithDamagedImageDataIsBadImage) {
  // A real crop whose header is intact but whose compressed pixels are not:
  // the size checks pass, the decoder must still refuse it.
  auto bad = robot(server_->port(), "damaged-png-robot");
  ASSERT_TRUE(bad);
  v1::Frame f = recording_frame(frame_groups().front(), 9);
  ASSERT_GT(f.crops_size(), 0);
  std::string& data = *f.mutable_crops(0)->mutable_data();
  ASSERT_GT(data.size(), 100u);
  for (std::size_t i = 60; i < data.size() - 20; i += 7) data[i] = static_cast<char>(data[i] ^ 0x5A);
  ASSERT_TRUE(bad->send(MessageType::kFrame, f));
  EXPECT_TRUE(expect_frame_error(*bad, v1::RESULT_CODE_BAD_IMAGE, false, 9));
  // And the session goes on: the next frame is served.
  Streamer stream;
  stream.next_id = 10;
  stream.t_ns = f.t_ns() + 1'000'000'000;
  EXPECT_TRUE(served(*bad, stream));
}

// The recording's frame with its crops re-encoded as GRAY8_SUB_ZSTD.
v1::Frame as_zstd(v1::Frame frame) {
  for (v1::Crop& crop : *frame.mutable_crops()) {
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(crop.data().data());
    auto image = decode_png_gray8({bytes, crop.data().size()});
    EXPECT_TRUE(image) << image.error().message;
    auto encoded = encode_zstd_gray8(image->view());
    EXPECT_TRUE(encoded) << encoded.error().message;
    crop.set_encoding(v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD);
    crop.set_data(encoded->data(), encoded->size());
  }
  return frame;
}

TEST_F(ServerSystemTest, ZstdCropsAreServedAndDamagedOnesAreBadImage) {
  auto robot_client = robot(server_->port(), "zstd-robot");
  ASSERT_TRUE(robot_client);
  const v1::Frame good = as_zstd(recording_frame(frame_groups().front(), 11));
  ASSERT_GT(good.crops_size(), 0);
  ASSERT_TRUE(robot_client->send(MessageType::kFrame, good));
  const auto answer = robot_client->read();
  ASSERT_TRUE(answer) << describe(answer);
  EXPECT_TRUE(answer->type == MessageType::kPosition || answer->type == MessageType::kNoFix) << describe(answer);

  // Header intact (the I/O thread's check passes), pixels damaged: the
  // checksum catches it on the worker.
  v1::Frame damaged = as_zstd(recording_frame(frame_groups().front(), 12));
  damaged.set_t_ns(good.t_ns() + 1);
  std::string& data = *damaged.mutable_crops(0)->mutable_data();
  ASSERT_GT(data.size(), 100u);
  for (std::size_t i = 40; i < data.size() - 20; i += 7) data[i] = static_cast<char>(data[i] ^ 0x5A);
  ASSERT_TRUE(robot_client->send(MessageType::kFrame, damaged));
  EXPECT_TRUE(expect_frame_error(*robot_client, v1::RESULT_CODE_BAD_IMAGE, false, 12));

  // A crop whose frame states more bytes than declared is the oversized
  // image attack, refused on the I/O thread before anything is decoded.
  v1::Frame larger = as_zstd(recording_frame(frame_groups().front(), 13));
  larger.set_t_ns(good.t_ns() + 2);
  v1::Crop* crop = larger.mutable_crops(0);
  crop->set_height_px(crop->height_px() - 1);
  ASSERT_TRUE(robot_client->send(MessageType::kFrame, larger));
  EXPECT_TRUE(expect_frame_error(*robot_client, v1::RESULT_CODE_IMAGE_TOO_LARGE, false, 13));

  Streamer stream;
  stream.next_id = 14;
  stream.t_ns = good.t_ns() + 1'000'000'000;
  EXPECT_TRUE(served(*robot_client, stream)) << "not fatal";
}

TEST_F(ServerSystemTest, OversizedCropIsImageTooLarge) {
  auto bad = robot(server_->port(), "oversized-crop-robot");
  ASSERT_TRUE(bad);
  // max_crop_pixels is 256 * 256 by default; 257 x 257 is one row and column more.
  const std::uint32_t side = 257;
  ASSERT_GE(recording_->meta.camera.width_px, static_cast<int>(side));
  ASSERT_GE(recording_->meta.camera.height_px, static_cast<int>(side));
  v1::Frame f = empty_frame(8, 2'000'000'000);
  v1::Crop* c = f.add_crops();
  c->set_width_px(side);
  c->set_height_px(side);
  c->set_encoding(v1::IMAGE_ENCODING_RAW_GRAY8);
  c->set_data(std::string(side * side, '\0'));
  ASSERT_TRUE(bad->send(MessageType::kFrame, f));
  EXPECT_TRUE(expect_frame_error(*bad, v1::RESULT_CODE_IMAGE_TOO_LARGE, false, 8));
}

TEST_F(ServerSystemTest, NanYawIsInvalidValue) {
  auto bad = robot(server_->port(), "nan-yaw-robot");
  ASSERT_TRUE(bad);
  ASSERT_TRUE(bad->send(MessageType::kYaw, yaw(1'000'000'000, std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(expect_error(*bad, v1::RESULT_CODE_INVALID_VALUE, false));
  Streamer s;
  s.t_ns = 2'000'000'000;
  EXPECT_TRUE(served(*bad, s)) << "not fatal";
}

TEST_F(ServerSystemTest, YawGoingBackwardsIsTimestampOutOfOrder) {
  auto bad = robot(server_->port(), "backwards-robot");
  ASSERT_TRUE(bad);
  ASSERT_TRUE(bad->send(MessageType::kYaw, yaw(2'000'000'000, 0.2)));
  ASSERT_TRUE(bad->send(MessageType::kYaw, yaw(1'000'000'000, 0.2)));
  EXPECT_TRUE(expect_error(*bad, v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER, false));
  Streamer s;
  s.t_ns = 3'000'000'000;
  EXPECT_TRUE(served(*bad, s)) << "not fatal";
}

TEST_F(ServerSystemTest, PingIsAnsweredWithPong) {
  auto client = robot(server_->port(), "pinging-robot");
  ASSERT_TRUE(client);
  v1::Ping ping;
  ping.set_nonce(424242);
  ping.set_client_send_ns(123456789);
  ASSERT_TRUE(client->send(MessageType::kPing, ping));
  const auto r = client->read();
  ASSERT_TRUE(r && r->type == MessageType::kPong) << describe(r);
  const auto pong = parse_as<v1::Pong>(*r);
  ASSERT_TRUE(pong);
  EXPECT_EQ(pong->nonce(), 424242u);
  EXPECT_EQ(pong->client_send_ns(), 123456789);
  EXPECT_GT(pong->server_receive_ns(), 0);
  EXPECT_LE(pong->server_receive_ns(), pong->server_send_ns());
}

// ---- positions and maps ---------------------------------------------------------

TEST_F(ServerSystemTest, SimulatedCropGivesTheRenderedPosition) {
  auto client = robot(server_->port(), "positioned-robot");
  ASSERT_TRUE(client);
  int positions = 0;
  for (const v1::Position& p : stream_positions(*client, 10, 100)) {
    if (p.source() != v1::POSITION_SOURCE_VLP) continue;
    const auto truth = truth_at(p.t_ns());
    ASSERT_TRUE(truth);
    EXPECT_NEAR(p.x_m(), truth->x_m, 0.05) << "frame " << p.frame_id();
    EXPECT_NEAR(p.y_m(), truth->y_m, 0.05) << "frame " << p.frame_id();
    EXPECT_EQ(p.covariance_size(), 36);
    EXPECT_GT(p.led_ids_size(), 0);
    ++positions;
  }
  EXPECT_GE(positions, 1) << "at least one VLP fix from the simulated crops";
}

// The HTTP API shows each robot's latest position as it was sent, and its
// session's counts (issue 14).
TEST_F(ServerSystemTest, HttpApiShowsTheLatestPositionSent) {
  auto client = robot(server_->port(), "api-robot");
  ASSERT_TRUE(client);
  const std::vector<v1::Position> sent = stream_positions(*client, 10, 500);
  ASSERT_FALSE(sent.empty());
  const v1::Position& last = sent.back();
  const auto vlp_fixes = std::count_if(sent.begin(), sent.end(),
                                       [](const v1::Position& p) { return p.source() == v1::POSITION_SOURCE_VLP; });

  auto robots = testing::http_get(server_->http_port(), "/api/v1/buildings/" + recording_->meta.building + "/robots",
                                  reader_credential_->token);
  ASSERT_TRUE(robots && robots->status == 200u) << (robots ? robots->body() : "no answer");
  const nlohmann::json doc = nlohmann::json::parse(robots->body());
  const nlohmann::json* mine = nullptr;
  for (const nlohmann::json& r : doc["robots"]) {
    if (r["robot_id"] == "api-robot") mine = &r;
  }
  ASSERT_NE(mine, nullptr) << doc.dump();
  const nlohmann::json& position = (*mine)["position"];
  EXPECT_EQ(position["t_ns"], last.t_ns());
  EXPECT_EQ(position["source"], last.source() == v1::POSITION_SOURCE_VLP ? "vlp" : "odometry");
  EXPECT_DOUBLE_EQ(position["pose"]["x_m"].get<double>(), last.x_m());
  EXPECT_DOUBLE_EQ(position["pose"]["y_m"].get<double>(), last.y_m());
  EXPECT_DOUBLE_EQ(position["pose"]["yaw_rad"].get<double>(), last.yaw_rad());
  ASSERT_EQ(position["covariance"].size(), 36u);
  for (int i = 0; i < 36; ++i) EXPECT_DOUBLE_EQ(position["covariance"][i].get<double>(), last.covariance(i)) << i;
  ASSERT_EQ(position["led_ids"].size(), static_cast<std::size_t>(last.led_ids_size()));
  for (int i = 0; i < last.led_ids_size(); ++i) EXPECT_EQ(position["led_ids"][i], last.led_ids(i));
  EXPECT_EQ(position["map_version"], last.map_version());
  EXPECT_GE(position["age_s"].get<double>(), 0.0);
  EXPECT_EQ((*mine)["vlp_fixes"], vlp_fixes);

  auto sessions = testing::http_get(server_->http_port(), "/api/v1/sessions", reader_credential_->token);
  ASSERT_TRUE(sessions && sessions->status == 200u);
  bool listed = false;
  const nlohmann::json listing = nlohmann::json::parse(sessions->body());
  for (const nlohmann::json& s : listing["sessions"]) {
    if (s["robot_id"] != "api-robot") continue;
    listed = true;
    EXPECT_EQ(s["frames_received"], 10);
    EXPECT_EQ(s["frames_answered"], 10);
    EXPECT_EQ(s["vlp_fixes"], vlp_fixes);
    EXPECT_DOUBLE_EQ(s["fix_rate"].get<double>(), static_cast<double>(vlp_fixes) / 10.0);
  }
  EXPECT_TRUE(listed) << sessions->body();
}

// Answers normally leave on the worker that made them; once the client's
// socket is full they must queue behind the rest of a partly sent answer,
// whole and in order, and go when the client reads again.
TEST_F(ServerSystemTest, AnswersToASlowReaderArriveWholeAndInOrder) {
  auto client = robot(server_->port(), "slow-reader", nullptr, 2048);
  ASSERT_TRUE(client);
  constexpr std::uint64_t kSent = 4000;  // answers far beyond both socket buffers
  TimeNs t = 1'000'000'000;
  for (std::uint64_t id = 1; id <= kSent; ++id, t += 10'000'000) {
    ASSERT_TRUE(client->send(MessageType::kYaw, yaw(t - 1'000'000, 0.1)));
    ASSERT_TRUE(client->send(MessageType::kFrame, empty_frame(id, t)));
  }
  ASSERT_TRUE(client->send(MessageType::kYaw, yaw(t, 0.1)));
  std::this_thread::sleep_for(500ms);  // the server answers into a full socket meanwhile
  // Every frame gets one answer: its NoFix (in frame order) or, where the
  // robot outran the decoder, FRAME_DROPPED.
  std::vector<int> answers(kSent + 1, 0);
  std::uint64_t last_no_fix = 0, no_fixes = 0, received = 0;
  while (received < kSent) {
    const auto r = client->read();
    ASSERT_TRUE(r) << "after " << received << " answers";
    ++received;
    std::uint64_t id = 0;
    if (r->type == MessageType::kError) {
      const auto e = parse_as<v1::Error>(*r);
      ASSERT_TRUE(e && e->code() == v1::RESULT_CODE_FRAME_DROPPED) << describe(r);
      id = e->frame_id();
    } else {
      ASSERT_EQ(r->type, MessageType::kNoFix) << describe(r);
      const auto no_fix = parse_as<v1::NoFix>(*r);
      ASSERT_TRUE(no_fix);
      id = no_fix->frame_id();
      EXPECT_GT(id, last_no_fix) << "answers out of frame order";
      last_no_fix = id;
      ++no_fixes;
    }
    ASSERT_TRUE(id >= 1 && id <= kSent) << describe(r);
    EXPECT_EQ(++answers[id], 1) << "frame " << id << " answered twice";
  }
  EXPECT_GE(no_fixes, 100u);
  // The session is still in step: the next frame is answered at once.
  Streamer more;
  more.next_id = kSent + 1;
  more.t_ns = t + 100'000'000;
  EXPECT_TRUE(served(*client, more));
}

TEST_F(ServerSystemTest, MapUploadWhileStreamingSwitchesTheSessionToTheNewVersion) {
  v1::HelloReply hello_reply;
  auto client = robot(server_->port(), "streaming-robot", &hello_reply);
  ASSERT_TRUE(client);
  const std::uint64_t old_version = hello_reply.map_version();
  ASSERT_GT(old_version, 0u);
  const std::vector<std::size_t> groups = frame_groups();
  std::size_t next_yaw = 0;
  std::uint64_t id = 0;
  std::uint64_t new_version = 0;
  int positions_after = 0;
  const std::size_t half = groups.size() / 2;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    if (k == half) {
      RawClient admin(server_->port(), tls_client());
      ASSERT_TRUE(admin.connected());
      v1::AdminRequest request;
      request.set_request_id(77);
      request.set_credentials(admin_credential_->token);
      *request.mutable_map_put()->mutable_map() = proto::ToProto(*recording_->map);
      ASSERT_TRUE(admin.send(MessageType::kAdminRequest, request));
      const auto r = admin.read();
      ASSERT_TRUE(r && r->type == MessageType::kAdminReply) << describe(r);
      const auto reply = parse_as<v1::AdminReply>(*r);
      ASSERT_TRUE(reply);
      EXPECT_EQ(reply->request_id(), 77u);
      ASSERT_EQ(reply->result(), v1::RESULT_CODE_OK) << reply->message();
      new_version = reply->map_summary().version();
      ASSERT_GT(new_version, old_version);
    }
    const TimeNs t_ns = recording_->frames[groups[k]].t_ns;
    send_yaw_until(*client, &next_yaw, t_ns + 100'000'000);
    ASSERT_TRUE(client->send(MessageType::kFrame, recording_frame(groups[k], ++id)));
    const auto r = client->read();
    ASSERT_TRUE(r && (r->type == MessageType::kPosition || r->type == MessageType::kNoFix))
        << "frame " << k << ": " << describe(r);
    if (r->type != MessageType::kPosition) continue;
    const auto p = parse_as<v1::Position>(*r);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->frame_id(), id);
    if (k < half) {
      EXPECT_EQ(p->map_version(), old_version) << "frame " << k;
    } else {
      EXPECT_EQ(p->map_version(), new_version) << "frame " << k << " after the upload";
      ++positions_after;
    }
  }
  EXPECT_GE(positions_after, 1) << "the session was not dropped and kept getting positions";
}

// ---- identification near the last fix (own servers: hint on and off) ---------------

// Streams the recording; once the first VLP fix is in, uploads the map plus
// a twin of the LED that gave it (same frequency, 8 m away, which map
// validation allows). Returns the VLP fixes that still name that LED after.
int fixes_naming_the_twinned_led_after_upload(server::Server& server, const std::string& admin_token,
                                              const Recording& recording,
                                             const std::vector<std::size_t>& groups,
                                             v1::Frame (*frame_at)(std::size_t, std::uint64_t),
                                             std::unique_ptr<RawClient> client) {
  std::size_t next_yaw = 0;
  std::uint64_t id = 0;
  std::optional<std::uint32_t> twinned;
  int after = 0;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const TimeNs t_ns = recording.frames[groups[k]].t_ns;
    const auto& rows = recording.yaw;
    while (next_yaw < rows.size() && rows[next_yaw].t_ns <= t_ns + 100'000'000) {
      v1::Yaw y;
      y.set_t_ns(rows[next_yaw].t_ns);
      y.set_yaw_rad(rows[next_yaw].yaw_rad);
      y.set_source(v1::YAW_SOURCE_IMU);
      EXPECT_TRUE(client->send(MessageType::kYaw, y));
      ++next_yaw;
    }
    EXPECT_TRUE(client->send(MessageType::kFrame, frame_at(groups[k], ++id)));
    const auto r = client->read();
    if (!r || (r->type != MessageType::kPosition && r->type != MessageType::kNoFix)) {
      ADD_FAILURE() << "frame " << k << ": " << describe(r);
      return after;
    }
    if (r->type != MessageType::kPosition) continue;
    const auto p = parse_as<v1::Position>(*r);
    if (!p || p->source() != v1::POSITION_SOURCE_VLP || p->led_ids_size() == 0) continue;
    if (twinned) {
      for (std::uint32_t led : p->led_ids()) after += led == *twinned ? 1 : 0;
      continue;
    }
    twinned = p->led_ids(0);
    LedMap map = *recording.map;
    const Led* original = map.find(*twinned);
    EXPECT_NE(original, nullptr);
    if (original == nullptr) return after;
    Led twin = *original;
    twin.id = 900;
    twin.position_m.x() += 8.0;
    map.leds.push_back(twin);
    RawClient admin(server.port(), tls_client());
    v1::AdminRequest request;
    request.set_request_id(1);
    request.set_credentials(admin_token);
    *request.mutable_map_put()->mutable_map() = proto::ToProto(map);
    EXPECT_TRUE(admin.send(MessageType::kAdminRequest, request));
    const auto reply = admin.read();
    const auto parsed = reply ? parse_as<v1::AdminReply>(*reply) : std::nullopt;
    EXPECT_TRUE(parsed && parsed->result() == v1::RESULT_CODE_OK) << describe(reply);
  }
  EXPECT_TRUE(twinned) << "no VLP fix before the upload";
  return after;
}

TEST_F(ServerSystemTest, LastFixTellsApartLedsThatReuseAFrequency) {
  auto with_hint = start_server(*root_ / "hint-on", 30000, 3000);
  auto without_hint = start_server(*root_ / "hint-off", 30000, 0);
  ASSERT_TRUE(with_hint && without_hint);
  const std::vector<std::size_t> groups = frame_groups();
  const int hinted = fixes_naming_the_twinned_led_after_upload(*with_hint, admin_credential_->token, *recording_, groups, recording_frame,
                                                               robot(with_hint->port(), "hinted-robot"));
  const int unhinted = fixes_naming_the_twinned_led_after_upload(*without_hint, admin_credential_->token, *recording_, groups,
                                                                 recording_frame, robot(without_hint->port(), "unhinted-robot"));
  EXPECT_GE(hinted, 1) << "the last fix should pick the near one of the two LEDs";
  EXPECT_EQ(unhinted, 0) << "without a hint a reused frequency is ambiguous";
  with_hint->request_stop();
  without_hint->request_stop();
  with_hint->wait();
  without_hint->wait();
}

// ---- graceful shutdown (its own server: this one is stopped) -------------------------

TEST_F(ServerSystemTest, ShutdownAnswersEveryFrameInFlightBeforeClosing) {
  auto own = start_server(*root_ / "shutdown-server", 30000);
  ASSERT_TRUE(own);
  auto client = robot(own->port(), "robot-at-shutdown");
  ASSERT_TRUE(client);
  // Yaw only up to the first frame: with the interpolate policy every frame
  // then waits inside the server for the sample after its exposure, and the
  // later ones are still queued for decoding, when the stop comes.
  const std::vector<std::size_t> groups = frame_groups();
  const std::size_t frames = std::min<std::size_t>(groups.size(), 6);
  std::size_t next_yaw = 0;
  send_yaw_until(*client, &next_yaw, recording_->frames[groups[0]].t_ns - 1);
  std::vector<std::uint64_t> unanswered;
  for (std::size_t k = 0; k < frames; ++k) {
    ASSERT_TRUE(client->send(MessageType::kFrame, recording_frame(groups[k], 500 + k)));
    unanswered.push_back(500 + k);
  }
  // The Pong proves the server has read every frame (one reader, in
  // order); what it has read is in flight and must be answered. Bytes still
  // in the socket at the stop are not: the server stops reading first.
  v1::Ping ping;
  ping.set_nonce(42);
  ASSERT_TRUE(client->send(MessageType::kPing, ping));
  bool stopped = false;

  // Every frame gets its Position or NoFix, and only then the fatal
  // SHUTTING_DOWN error, and then the connection closes.
  bool shutting_down = false;
  while (!shutting_down) {
    const auto r = client->read();
    ASSERT_TRUE(r) << unanswered.size() << " frames unanswered when the server closed";
    std::uint64_t id = 0;
    if (r->type == MessageType::kPong) {
      ASSERT_FALSE(stopped);
      own->request_stop();
      stopped = true;
      continue;
    }
    if (r->type == MessageType::kPosition) {
      id = parse_as<v1::Position>(*r).value().frame_id();
    } else if (r->type == MessageType::kNoFix) {
      id = parse_as<v1::NoFix>(*r).value().frame_id();
    } else if (r->type == MessageType::kError) {
      const auto e = parse_as<v1::Error>(*r);
      ASSERT_TRUE(e);
      ASSERT_EQ(e->code(), v1::RESULT_CODE_SHUTTING_DOWN) << describe(r);
      EXPECT_TRUE(e->fatal());
      shutting_down = true;
      continue;
    } else {
      FAIL() << "unexpected " << describe(r);
    }
    const auto it = std::find(unanswered.begin(), unanswered.end(), id);
    ASSERT_NE(it, unanswered.end()) << "answer for frame " << id << ", which was not sent or answered twice";
    unanswered.erase(it);
  }
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(unanswered.empty()) << unanswered.size() << " frames answered by nothing but SHUTTING_DOWN";
  EXPECT_TRUE(client->wait_closed(5s));
  own->wait();
}

// ---- idle timeout (its own server: a short idle timeout) -------------------------

TEST(ServerIdleTest, SilentClientIsClosedAfterTheIdleTimeout) {
  // The suite's recording is not needed: a map with one LED is enough.
  const auto dir = temp_dir("idle");
  auto store = storage::MapStore::open(dir / "maps.db");
  ASSERT_TRUE(store.ok()) << store.error().message;
  LedMap map;
  map.building = "idle-building";
  Led led;
  led.id = 1;
  led.frequency_hz = 2000;
  led.position_m = {1.0, 1.0, 3.0};
  led.diameter_m = 0.1;
  map.leds.push_back(led);
  auto put = (*store)->put_map(map);
  ASSERT_TRUE(put.ok()) << put.error().message;
  const testing::TestCredential reader = testing::make_test_credential("reader", auth::Role::kReadOnly, "");
  testing::store_credential(**store, reader);
  std::shared_ptr<storage::MapStore> shared = std::move(*store);
  server::ServerConfig config;
  config.listen_address = "127.0.0.1";
  config.port = 0;
  config.data_dir = dir.string();
  config.admin_token = kAdminToken;
  config.worker_threads = 1;
  config.log_level = "warn";
  config.limits.idle_timeout_ms = 300;
  testing::use_test_tls(config);
  server::Server server(config, std::make_shared<server::StoreMapSource>(shared),
                        std::make_shared<server::StoreCredentialSource>(shared));
  ASSERT_TRUE(server.start().ok());

  // A client that keeps pinging stays connected all along.
  RawClient lively(server.port(), tls_client());
  RawClient silent(server.port(), tls_client());
  ASSERT_TRUE(lively.connected());
  ASSERT_TRUE(silent.connected());
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 8; ++i) {
    v1::AdminRequest request;  // an admin session: no camera needed
    request.set_request_id(static_cast<std::uint64_t>(i + 1));
    request.set_credentials(reader.token);
    request.mutable_map_list();
    ASSERT_TRUE(lively.send(MessageType::kAdminRequest, request));
    const auto r = lively.read();
    ASSERT_TRUE(r && r->type == MessageType::kAdminReply) << describe(r);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_TRUE(expect_error(silent, v1::RESULT_CODE_IDLE_TIMEOUT, true));
  EXPECT_TRUE(silent.wait_closed(5s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
  v1::Ping ping;
  ping.set_nonce(1);
  ASSERT_TRUE(lively.send(MessageType::kPing, ping));
  const auto pong = lively.read();
  EXPECT_TRUE(pong && pong->type == MessageType::kPong) << describe(pong);
  server.request_stop();
  server.wait();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vlp
