#pragma once
// The plain values robot firmware exchanges with the SDK. SI units, names
// carry them; times are integer nanoseconds of the robot's clock; poses are
// base_link in the building's map frame (REP-105), yaw counter-clockwise
// about +z (REP-103).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <vlp/export.h>
#include <vlp/result.h>

namespace vlp::sdk {

// Pinhole camera with OpenCV distortion and a rolling shutter, as in the
// recording format's recording.json: x right, y down, z along the optical
// axis; sensor row r starts exposing r * line_time_s after row 0.
struct CameraIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  double line_time_s = 0.0;            // start-to-start delay between rows
  double exposure_s = 0.0;             // each row's exposure time
};

// The camera frame in base_link: p_base = rotation * p_cam + translation_m.
// An upward camera whose image x axis points forward has rotation = identity.
struct Mount {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // 3x3 row-major
  std::array<double, 3> translation_m{};
};

// How the server pairs each frame with a yaw sample, always at the instant
// the frame's LED was exposed and never across a gap in the yaw stream
// (docs/server.md, "Answers do not depend on arrival timing").
enum class SyncPolicy {
  kServerDefault,  // the server's choice (interpolate)
  kFilter,         // nearest yaw sample within an adaptive interval (<= 50 ms)
  kLatest,         // the newest sample at or before the exposure (<= 50 ms old)
  kInterpolate,    // interpolated between the samples around the exposure (<= 100 ms apart)
};

enum class SessionMode {
  kPositioning,
  kSurvey,  // map building: frames plus send_slam_pose
};

// What a positioning session does with what the server learnt about this
// robot id before (mount tilt, disc scale, yaw bias; docs/server.md).
enum class LearningUse {
  kContinue,   // start from what the server stored, store what is learnt
  kFresh,      // start from zero (after a re-mount), store what is learnt
  kEphemeral,  // start from zero, store nothing: replays and tests
};

enum class YawSource { kImu, kImuMag, kOdom, kFused };

enum class PositionSource {
  kUnspecified,
  kVlp,    // solved from the LEDs of that frame
  kOdom,   // dead reckoning since the last VLP fix
  kFused,  // a filter's estimate
};

enum class NoFixReason {
  kUnspecified,
  kNoLight,       // no modulated light in the frame
  kUnknownLed,    // frequency matches no LED of the map
  kAmbiguousLed,  // frequency matches more than one
  kLedCutOff,     // disc too cut off to measure
  kNoYaw,         // no yaw sample close enough in time
  kSolverFailed,
  kNoMap,
  kBadImage,
  kSurvey,  // survey session: the frame went into the building's survey (no position)
};

// How crops travel to the server (Crop.encoding, docs/protocol.md).
enum class CropEncoding {
  kPng,          // 8-bit gray PNG: any image tool reads it
  kGray8SubZstd  // PNG's Sub-filtered rows in one zstd frame: ~7 % smaller, ~1.7x faster for the server
};

VLP_SDK_EXPORT const char* to_string(SyncPolicy policy);
VLP_SDK_EXPORT const char* to_string(CropEncoding encoding);
VLP_SDK_EXPORT const char* to_string(YawSource source);
VLP_SDK_EXPORT const char* to_string(PositionSource source);
VLP_SDK_EXPORT const char* to_string(NoFixReason reason);

// Non-owning 8-bit grayscale pixels, row-major; stride_bytes >= width_px.
// The SDK copies what it needs before the call that takes it returns.
struct GrayImage {
  const std::uint8_t* pixels = nullptr;
  int width_px = 0;
  int height_px = 0;
  int stride_bytes = 0;
};

// An LED region the robot cropped itself. roi_x/y_px: where the crop's
// top-left pixel lies in the full sensor frame.
struct Crop {
  int roi_x_px = 0;
  int roi_y_px = 0;
  GrayImage image;
};

// Wheel odometry: base_link in the odom frame, with forward speed and yaw rate.
struct Odometry {
  std::int64_t t_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double vx_mps = 0.0;
  double wz_radps = 0.0;
};

// Survey sessions: base_link in the map frame from the robot's own SLAM.
struct SlamPose {
  std::int64_t t_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;
};

// The server's answer to a frame that gave a pose.
struct Position {
  std::uint64_t frame_id = 0;  // as returned by send_frame / send_crops
  std::int64_t t_ns = 0;       // robot-clock time the pose holds for
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;
  // 6x6 row-major, REP-103 order x y z roll pitch yaw; roll and pitch are
  // not observed (variance 1e6).
  std::array<double, 36> covariance{};
  PositionSource source = PositionSource::kUnspecified;
  std::vector<std::uint32_t> led_ids;  // the LEDs used
  std::int64_t sync_gap_ns = 0;        // exposure to the yaw sample used
  std::uint64_t map_version = 0;
  std::int64_t processing_ns = 0;      // server time from frame in to answer out
};

// The server's answer to a frame that gave no pose.
struct NoFix {
  std::uint64_t frame_id = 0;
  std::int64_t t_ns = 0;
  NoFixReason reason = NoFixReason::kUnspecified;
  std::string message;
};

enum class ConnectionState {
  kDisconnected,  // not started yet, or the session just ended
  kConnecting,    // TCP connect and handshake in progress
  kConnected,     // handshake accepted: data flows
  kBackoff,       // waiting before the next attempt
  kStopped,       // stop() was called
};

VLP_SDK_EXPORT const char* to_string(ConnectionState state);

// A connection state change with what caused it.
struct ConnectionStatus {
  ConnectionState state = ConnectionState::kDisconnected;
  Result last_error = Result::kOk;  // why the last attempt or session ended
  std::string message;              // the details, e.g. "connect 10.0.0.2:7400: refused"
  std::string endpoint;             // host:port being tried or in use
  std::uint32_t attempt = 0;        // consecutive failed attempts so far
  std::int64_t retry_in_ms = 0;     // kBackoff: the wait before the next attempt
  std::string session_id;           // kConnected: from the server's HelloReply
  std::uint64_t map_version = 0;    // kConnected: the building's map version
};

// Counters since construction; a snapshot, consistent per field.
struct ClientStats {
  std::uint64_t frames_submitted = 0;       // accepted by send_frame / send_crops
  std::uint64_t frames_dropped_queue = 0;   // oldest dropped on board: queue full
  std::uint64_t frames_sent = 0;            // written to the socket
  std::uint64_t frames_dropped_server = 0;  // the server reported RESULT_CODE_FRAME_DROPPED
  std::uint64_t crops_sent = 0;
  std::uint64_t crops_skipped = 0;          // over the server's crop limits
  std::uint64_t positions_received = 0;
  std::uint64_t no_fixes_received = 0;
  std::uint64_t errors_received = 0;        // Error messages from the server
  std::uint64_t yaw_sent = 0;
  std::uint64_t odometry_sent = 0;
  std::uint64_t slam_poses_sent = 0;
  std::uint64_t samples_dropped = 0;        // yaw/odometry/slam: buffer full while disconnected
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t connects = 0;               // handshakes accepted
  // Frames written again after a reconnect because the previous session
  // had not answered them (positioning sessions; with the samples of the
  // second before them, so the new session can match their yaw).
  std::uint64_t frames_resent = 0;
  std::uint64_t recording_errors = 0;       // rows or images the recorder could not write
  std::uint32_t queued_frames = 0;          // waiting on board right now
  std::uint32_t queued_samples = 0;         // yaw/odometry/slam waiting on board right now
  // Server clock minus robot clock (NTP-style, from the Ping/Pong with the
  // shortest round trip among the recent ones). Valid once clock_offset_valid.
  bool clock_offset_valid = false;
  std::int64_t clock_offset_ns = 0;
  std::int64_t round_trip_ns = 0;
};

}  // namespace vlp::sdk
