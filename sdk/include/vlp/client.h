#pragma once
// vlp::sdk::Client: what robot firmware links to get its position from the
// vlp server. It connects in the background, streams camera frames (or
// ready LED crops), yaw and odometry, and hands back positions through
// subscription callbacks and latest_position().
//
// Threads. The SDK runs its own threads: a network thread (connect,
// handshake, read, write, ping) and a frame thread (find the LEDs with the
// core ROI extractor, PNG-compress the crops), plus a recording thread when
// recording_dir is set. Every callback is called on the network thread, one
// at a time, in the order the server answered; callbacks must return quickly
// and must not block (copy the value out and signal your own thread).
//
// Thread safety. Every method may be called from any thread at any time.
// send_* never block: they copy into a bounded queue and return; when a
// queue is full its oldest entry is dropped and counted (ClientStats).
// stop() and the destructor wait for the SDK's threads to finish.
//
// No exceptions leave the SDK; every call returns a Result.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <vlp/export.h>
#include <vlp/result.h>
#include <vlp/subscription.h>
#include <vlp/types.h>

namespace vlp::sdk {

// Named limits on the configuration (checked by validate()).
inline constexpr std::size_t kMaxEndpoints = 16;
inline constexpr std::uint32_t kMaxQueuedFramesLimit = 256;
inline constexpr std::uint32_t kMaxBufferedSamplesLimit = 10'000;
inline constexpr std::chrono::milliseconds kMaxSampleHoldLimit{1'000};
inline constexpr std::size_t kMaxCropsPerFrame = 32;

// The knobs of the on-board LED finder (core RoiExtractor). The defaults
// suit the reference camera (2048x1536, LEDs of 10-20 cm at 2.5-3 m).
struct RoiExtractionOptions {
  int decimation = 4;                // block-maximum decimation before labelling, 1..16
  int min_threshold = 60;            // absolute floor of "light", 0..255
  double relative_threshold = 0.35;  // of (peak - median) above the median
  int min_contrast = 40;             // below this peak - median: no light at all
  int max_rois = 8;                  // largest first, 1..32
  int margin_px = 6;                 // added around each light
  int tracking_window_px = 96;       // search window around last frame's lights
  CropEncoding crop_encoding = CropEncoding::kGray8SubZstd;  // recordings store PNG either way
  int png_compression_level = 1;   // zlib 0..9; 1 is fast and ~3x on crops (also the recording's PNGs)
  int zstd_compression_level = 1;  // 1..19, for kGray8SubZstd; 1 is fast, higher gains little on noise
};

// How the connection to the server is secured (docs/sdk.md "TLS"). TLS 1.3
// is the default: the server's certificate must chain to ca_file and name
// the server (server_name, or each endpoint's host), else the attempt ends
// with Result::kCertificateRejected. Files are PEM; paths only, so that
// firmware needs no TLS library of its own.
struct TlsOptions {
  // Plain TCP, unencrypted and unauthenticated: only for a server
  // configured with transport "plain", on a network you trust. The other
  // fields must then be empty.
  bool plaintext = false;
  std::string ca_file;  // required unless plaintext
  // The name the server's certificate must carry (a DNS name, also sent as
  // SNI, or an IP address). Empty: the host of the endpoint connected to.
  // At most kMaxServerNameBytes.
  std::string server_name;
  // A client certificate and its key, for a server that asks for one;
  // both or neither.
  std::string certificate_file;
  std::string private_key_file;
};
inline constexpr std::size_t kMaxServerNameBytes = 253;  // a DNS name's limit

struct ClientConfig {
  // "host:port", tried in order on every connection attempt.
  std::vector<std::string> endpoints;
  TlsOptions tls;
  std::string robot_id;
  std::string building;
  std::string credentials;  // the building's robot token
  CameraIntrinsics camera;
  Mount mount;
  SyncPolicy sync_policy = SyncPolicy::kServerDefault;
  SessionMode mode = SessionMode::kPositioning;
  LearningUse learning = LearningUse::kContinue;
  // Flat floor: base_link height in the map frame, used by the solver as a
  // depth measurement. Empty: unknown.
  std::optional<double> floor_z_m;

  // Frames waiting on board (before and after LED extraction); when full the
  // oldest is dropped, so the newest frames are the ones that reach the
  // server. 1..kMaxQueuedFramesLimit.
  std::uint32_t max_queued_frames = 4;
  // Yaw, odometry and SLAM samples kept while disconnected (the newest;
  // older ones are dropped), sent after the next handshake so the server
  // can match the frames queued meanwhile. 0..kMaxBufferedSamplesLimit.
  std::uint32_t max_buffered_samples = 200;  // 2 s of yaw at 100 Hz
  // Yaw, odometry and SLAM samples wait up to this long for the next frame
  // and go out in the same write, ahead of it. The server uses samples only
  // to match frames, and a frame leaves the robot a readout after its
  // exposure, so the samples it needs are queued by then and lose nothing by
  // waiting; with 100 Hz yaw and 30 Hz frames a robot makes 30-40 writes a
  // second instead of 130 (docs/sdk.md). 0: every sample is written at
  // once. 0..kMaxSampleHoldLimit.
  std::chrono::milliseconds sample_hold{50};

  // Reconnection: the wait doubles from min to max after every failed
  // attempt, each wait drawn uniformly from [wait/2, wait] so a fleet that
  // lost its server does not come back in lockstep.
  std::chrono::milliseconds reconnect_backoff_min{200};
  std::chrono::milliseconds reconnect_backoff_max{10'000};
  std::chrono::milliseconds connect_timeout{3'000};    // TCP connect + handshake
  std::chrono::milliseconds ping_interval{1'000};      // liveness and clock offset
  // No byte from the server for this long: the session is dead, reconnect.
  std::chrono::milliseconds receive_timeout{5'000};

  RoiExtractionOptions roi;

  // When set, everything sent is also written there as a recording
  // (recording.json, frames.csv + images/, yaw.csv, odom.csv, slam.csv).
  std::string recording_dir;

  // The robot's clock, in ns, for the Ping stamps that measure the clock
  // offset. Must be the clock the frame and yaw time stamps come from.
  // Empty: std::chrono::steady_clock.
  std::function<std::int64_t()> clock_ns;
};

// Ok, or kInvalidArgument / kInvalidCamera with `message` (if non-null)
// naming the field and value.
VLP_SDK_EXPORT Result validate(const ClientConfig& config, std::string* message = nullptr);

class VLP_SDK_EXPORT Client {
 public:
  explicit Client(ClientConfig config);
  ~Client();  // stop()
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Validates the configuration, starts the SDK's threads and returns at
  // once; connecting happens in the background (watch
  // subscribe_connection_state). kInvalidArgument / kInvalidCamera for a bad
  // config (details in connection_status().message); kOk if already
  // started. A stopped client cannot be started again.
  Result start();
  // Closes the connection and joins the SDK's threads; idempotent. Queued
  // frames and samples are discarded.
  void stop();
  // Blocks the calling thread until connected, or `timeout`: kOk,
  // kTimeout, or kNotConnected if the client is not running.
  Result wait_connected(std::chrono::milliseconds timeout);

  // A full camera frame (the whole sensor) exposed from t_ns (row 0). The
  // pixels are copied before return; the SDK finds and crops the LEDs on
  // its frame thread and sends one Frame with all the crops. *frame_id, if
  // given, receives the id the answer will carry.
  // kInvalidArgument (image not the camera's size), kTimestampOutOfOrder
  // (t_ns before the previous frame's), kNotConnected (not started).
  Result send_frame(std::int64_t t_ns, const GrayImage& frame, std::uint64_t* frame_id = nullptr);
  // LED crops the robot found itself, all of one frame; at most
  // kMaxCropsPerFrame. Empty is allowed (no light in this frame).
  Result send_crops(std::int64_t t_ns, std::span<const Crop> crops, std::uint64_t* frame_id = nullptr);
  // kInvalidValue (not finite), kTimestampOutOfOrder, kNotConnected.
  Result send_yaw(std::int64_t t_ns, double yaw_rad, YawSource source);
  Result send_odometry(const Odometry& odometry);
  // Survey sessions only (kInvalidArgument otherwise).
  Result send_slam_pose(const SlamPose& pose);

  Subscription subscribe_positions(std::function<void(const Position&)> callback);
  Subscription subscribe_no_fix(std::function<void(const NoFix&)> callback);
  // Called with every change of state from now on; connection_status()
  // gives the current one.
  Subscription subscribe_connection_state(std::function<void(const ConnectionStatus&)> callback);

  std::optional<Position> latest_position() const;
  ConnectionState connection_state() const;
  ConnectionStatus connection_status() const;
  ClientStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlp::sdk
