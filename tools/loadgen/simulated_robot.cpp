#include "tools/loadgen/simulated_robot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "transport/make_transport.h"

namespace vlp::loadgen {
namespace {

namespace asio = boost::asio;
using asio::awaitable;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);
// Frames remembered for latency; frame ids wrap around this ring.
constexpr std::size_t kSendRing = 1024;
constexpr std::uint32_t kMaxReplyBytes = 1u << 20;
constexpr auto kIdlePingPeriod = std::chrono::seconds(5);

// Appends a frame header for a body of `body_bytes` (which the caller appends next).
void append_header(proto::MessageType type, std::size_t body_bytes, std::string& out) {
  const auto header = proto::encode_header(type, static_cast<std::uint32_t>(body_bytes));
  out.append(reinterpret_cast<const char*>(header.data()), header.size());
}

// Appends `message` serialized in place; its ByteSizeLong() must have been called.
void append_serialized(const google::protobuf::MessageLite& message, std::size_t bytes, std::string& out) {
  const std::size_t at = out.size();
  out.resize(at + bytes);
  message.SerializeWithCachedSizesToArray(reinterpret_cast<std::uint8_t*>(out.data() + at));
}

// Appends one framed message to `out`: header, then the body serialized in place.
void append_message(proto::MessageType type, const google::protobuf::MessageLite& message, std::string& out) {
  const std::size_t body_bytes = message.ByteSizeLong();
  append_header(type, body_bytes, out);
  append_serialized(message, body_bytes, out);
}

std::string encoded(proto::MessageType type, const google::protobuf::MessageLite& message) {
  std::string out;
  append_message(type, message, out);
  return out;
}

// A Frame whose crops are serialized once: protobuf reads concatenated
// encodings as one message, so each frame is its few changing fields
// followed by the same bytes for the crops, and a robot sends exactly what
// serializing the whole Frame would give (in another field order) without
// copying the crops through protobuf every time.
class FrameEncoder {
 public:
  explicit FrameEncoder(const v1::Frame& constant_part) : constant_(constant_part.SerializeAsString()) {}

  void append(std::uint64_t frame_id, TimeNs t_ns, std::string& out) {
    changing_.set_frame_id(frame_id);
    changing_.set_t_ns(t_ns);
    const std::size_t changing_bytes = changing_.ByteSizeLong();
    append_header(proto::MessageType::kFrame, changing_bytes + constant_.size(), out);
    append_serialized(changing_, changing_bytes, out);
    out += constant_;
  }

 private:
  std::string constant_;
  v1::Frame changing_;
};

TimeNs clock_ns(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

struct Shared {
  std::array<Clock::time_point, kSendRing> sent{};
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_settled = 0;  // answered, or dropped by the server
  bool done = false;
};

// Fills `into` whole; false on an error or the end of the stream.
awaitable<bool> read_exactly(transport::Transport& connection, asio::mutable_buffer into) {
  auto* data = static_cast<std::uint8_t*>(into.data());
  for (std::size_t have = 0; have < into.size();) {
    auto [ec, n] = co_await connection.read_some(asio::buffer(data + have, into.size() - have));
    if (ec) co_return false;
    have += n;
  }
  co_return true;
}

awaitable<boost::system::error_code> write_all(transport::Transport& connection, const std::string& bytes) {
  const std::array<asio::const_buffer, 1> buffers{asio::buffer(bytes)};
  auto [ec, n] = co_await connection.write(buffers);
  co_return ec;
}

awaitable<void> read_replies(transport::Transport& connection, Shared& shared, const PreparedStop& stop,
                             LoadStats& stats) {
  // Replies are read through one buffer, many per read when they queue up,
  // as the server reads robots: the generator's own cost is part of the figure.
  constexpr std::size_t kReadBufferBytes = 64 * 1024;
  std::vector<std::uint8_t> buffer(kReadBufferBytes);
  std::size_t begin = 0, end = 0;
  const auto header_at = [&] {
    return proto::parse_header(std::span<const std::uint8_t, proto::kHeaderBytes>(buffer.data() + begin, proto::kHeaderBytes),
                               kMaxReplyBytes);
  };
  for (;;) {
    // A whole reply buffered: handle it. Otherwise read more.
    std::optional<proto::HeaderResult> header;
    if (end - begin >= proto::kHeaderBytes) {
      header = header_at();
      if (!header->ok) break;
      const std::size_t whole = proto::kHeaderBytes + header->header.body_bytes;  // <= kMaxReplyBytes + header
      if (end - begin < whole) {
        if (whole > buffer.size()) buffer.resize(whole);
        header.reset();
      }
    }
    if (!header) {
      std::memmove(buffer.data(), buffer.data() + begin, end - begin);
      end -= begin;
      begin = 0;
      auto [ec, n] = co_await connection.read_some(asio::buffer(buffer.data() + end, buffer.size() - end));
      if (ec) break;
      end += n;
      continue;
    }
    const std::span<const std::uint8_t> body(buffer.data() + begin + proto::kHeaderBytes, header->header.body_bytes);
    begin += proto::kHeaderBytes + header->header.body_bytes;
    const auto now = Clock::now();
    const auto record = [&](std::uint64_t frame_id) {
      if (!stats.recording) return;
      const auto sent = shared.sent[frame_id % kSendRing];
      stats.latencies_us.push_back(
          static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::microseconds>(now - sent).count()));
      stats.sent_ms.push_back(static_cast<std::uint32_t>(
          std::max<std::int64_t>(0, std::chrono::duration_cast<std::chrono::milliseconds>(sent - stats.epoch).count())));
    };
    switch (header->header.type) {
      case proto::MessageType::kPosition: {
        v1::Position position;
        if (!position.ParseFromArray(body.data(), static_cast<int>(body.size()))) break;
        record(position.frame_id());
        ++shared.frames_settled;
        if (stats.recording) stats.server_latencies_us.push_back(static_cast<std::uint32_t>(position.processing_ns() / 1000));
        if (position.source() == v1::POSITION_SOURCE_VLP) {
          ++stats.positions_vlp;
          const double error = std::hypot(position.x_m() - stop.truth.x_m, position.y_m() - stop.truth.y_m);
          if (stats.recording) stats.max_position_error_m = std::max(stats.max_position_error_m, error);
        } else {
          ++stats.positions_odom;
        }
        break;
      }
      case proto::MessageType::kNoFix: {
        v1::NoFix no_fix;
        if (!no_fix.ParseFromArray(body.data(), static_cast<int>(body.size()))) break;
        record(no_fix.frame_id());
        ++shared.frames_settled;
        ++stats.no_fixes;
        break;
      }
      case proto::MessageType::kError: {
        v1::Error error;
        if (!error.ParseFromArray(body.data(), static_cast<int>(body.size()))) break;
        if (error.code() == v1::RESULT_CODE_FRAME_DROPPED) {
          ++shared.frames_settled;
          ++stats.dropped;
        } else if (error.code() != v1::RESULT_CODE_SHUTTING_DOWN) {
          ++stats.errors;
        }
        break;
      }
      default: break;
    }
  }
  shared.done = true;
}

}  // namespace

awaitable<void> run_robot(int index, const PreparedScene& scene, const RobotSettings& settings, LoadStats& stats) {
  auto executor = co_await asio::this_coro::executor;
  Expected<std::unique_ptr<transport::Transport>> made =
      transport::make_client_transport(tcp::socket(executor), settings.tls, settings.server_name);
  if (!made) {
    ++stats.connect_failures;
    co_return;
  }
  transport::Transport& connection = **made;
  auto [ec] = co_await connection.socket().async_connect(settings.server, kTuple);
  if (ec || co_await connection.handshake()) {
    ++stats.connect_failures;
    co_return;
  }
  connection.socket().set_option(tcp::no_delay(true));
  const PreparedStop& stop = scene.stops[static_cast<std::size_t>(index) % scene.stops.size()];

  v1::Hello hello;
  hello.set_protocol_version(proto::kProtocolVersion);
  hello.set_robot_id("loadgen-" + std::to_string(index));
  hello.set_building(settings.building);
  hello.set_credentials(settings.credentials);
  *hello.mutable_camera() = proto::ToProto(scene.camera);
  *hello.mutable_mount() = proto::ToProto(scene.mount);
  hello.set_sync_policy(v1::SYNC_POLICY_INTERPOLATE);
  hello.set_flat_floor(true);
  hello.set_floor_z_m(stop.truth.z_m);
  hello.set_client_version("vlp-loadgen");
  const std::string hello_bytes = encoded(proto::MessageType::kHello, hello);
  if (co_await write_all(connection, hello_bytes)) {
    ++stats.connect_failures;
    co_return;
  }
  std::array<std::uint8_t, proto::kHeaderBytes> header_bytes{};
  const bool header_read = co_await read_exactly(connection, asio::buffer(header_bytes));
  const proto::HeaderResult header = proto::parse_header(header_bytes, kMaxReplyBytes);
  if (!header_read || !header.ok || header.header.type != proto::MessageType::kHelloReply) {
    ++stats.connect_failures;
    co_return;
  }
  std::vector<std::uint8_t> body(header.header.body_bytes);
  co_await read_exactly(connection, asio::buffer(body));
  v1::HelloReply reply;
  if (!reply.ParseFromArray(body.data(), static_cast<int>(body.size())) || reply.result() != v1::RESULT_CODE_OK) {
    ++stats.connect_failures;
    co_return;
  }
  ++stats.robots_connected;

  Shared shared;
  asio::co_spawn(executor, read_replies(connection, shared, stop, stats), [](std::exception_ptr) {});

  asio::steady_timer timer(executor);
  if (settings.idle) {
    std::uint64_t nonce = 0;
    while (Clock::now() < settings.stop_at && !shared.done) {
      timer.expires_after(kIdlePingPeriod);
      co_await timer.async_wait(kTuple);
      v1::Ping ping;
      ping.set_nonce(++nonce);
      const std::string bytes = encoded(proto::MessageType::kPing, ping);
      co_await write_all(connection, bytes);
    }
  } else {
    v1::Frame frame;
    frame.set_sensor_width_px(static_cast<std::uint32_t>(scene.camera.width_px));
    frame.set_sensor_height_px(static_cast<std::uint32_t>(scene.camera.height_px));
    for (const v1::Crop& crop : stop.crops) *frame.add_crops() = crop;
    FrameEncoder frames(frame);
    // As the SDK: the server matches yaw at each light's exposure, so a
    // frame waits only for the first sample stamped after its lowest crop
    // row was exposed; that one is written at once, not held.
    int lowest_row = 0;
    for (const v1::Crop& crop : stop.crops) {
      lowest_row = std::max(lowest_row, static_cast<int>(crop.roi_y() + crop.height_px()) - 1);
    }
    const auto lights_exposed_after = std::chrono::nanoseconds(
        static_cast<std::int64_t>(scene.camera.row_exposure_end_s(lowest_row) * 1e9));
    const auto yaw_period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / settings.yaw_hz));
    const auto frame_period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / settings.rate_hz));
    // Robots start spread over one frame period, as independent robots would.
    auto next_yaw = Clock::now() + (frame_period * (index % 97)) / 97;
    auto next_frame = next_yaw + settings.frame_age + yaw_period;
    std::uint64_t frame_id = 0;
    std::string out;
    // The last sent frame's exposure end, until a yaw sample after it is sent.
    std::optional<Clock::time_point> frame_awaits_yaw_after;
    v1::Yaw yaw;
    yaw.set_yaw_rad(stop.truth.yaw_rad);
    yaw.set_source(v1::YAW_SOURCE_IMU);
    while (!shared.done) {
      // The robot writes when a frame is due, when its oldest unsent yaw
      // sample has been held long enough, or at once for the first sample
      // after a sent frame's exposure (see the SDK's writer); samples taken
      // meanwhile (stamped at their sample times) ride along, so it need not
      // wake for each one.
      const bool closes_frame = frame_awaits_yaw_after && next_yaw >= *frame_awaits_yaw_after;
      const auto wake = std::min(next_frame, closes_frame ? next_yaw : next_yaw + settings.sample_hold);
      if (wake >= settings.stop_at) break;
      timer.expires_at(wake);
      co_await timer.async_wait(kTuple);
      out.clear();
      const auto now = Clock::now();
      while (next_yaw <= now) {
        yaw.set_t_ns(clock_ns(next_yaw));
        append_message(proto::MessageType::kYaw, yaw, out);
        next_yaw += yaw_period;
      }
      bool frame_due = false;
      if (next_frame <= now) {
        const auto exposed_at = next_frame - settings.frame_age;
        frames.append(++frame_id, clock_ns(exposed_at), out);
        frame_awaits_yaw_after = exposed_at + lights_exposed_after;
        next_frame += frame_period;
        frame_due = true;
      }
      if (out.empty()) continue;
      if (frame_due) {
        shared.sent[frame_id % kSendRing] = Clock::now();
        ++shared.frames_sent;
        ++stats.frames_sent;
      }
      // Every sample up to now is in this write (ahead of any frame in it).
      if (frame_awaits_yaw_after && next_yaw - yaw_period >= *frame_awaits_yaw_after) frame_awaits_yaw_after.reset();
      if (co_await write_all(connection, out)) break;
    }
  }
  // Let the last answers arrive, then close: every frame sent is answered
  // or dropped by the server, unless the drain time runs out first (then
  // it is counted as unanswered, so that no frame goes uncounted).
  const auto drain_until = Clock::now() + settings.drain;
  timer.expires_after(std::chrono::milliseconds(300));
  co_await timer.async_wait(kTuple);
  while (!shared.done && shared.frames_settled < shared.frames_sent && Clock::now() < drain_until) {
    timer.expires_after(std::chrono::milliseconds(10));
    co_await timer.async_wait(kTuple);
  }
  stats.unanswered += shared.frames_sent - std::min(shared.frames_settled, shared.frames_sent);
  connection.close();
  while (!shared.done) {
    timer.expires_after(std::chrono::milliseconds(5));
    co_await timer.async_wait(kTuple);
  }
}

}  // namespace vlp::loadgen
