#pragma once
// The one place where wire messages (vlp.v1) become core values and back
// (ToProto / FromProto, as in Cartographer). Everything from the wire is
// untrusted: FromProto checks the sizes of repeated fields before copying,
// that every number is finite, and then the core's own validate(), and its
// error message names the message and field that was wrong.
//
// Thread safety: free functions without shared state; safe from any thread.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "core/pose.h"
#include "core/yaw_synchronizer.h"
#include "proto/framing.h"
#include "vlp/v1/admin.pb.h"
#include "vlp/v1/common.pb.h"
#include "vlp/v1/robot.pb.h"

namespace google::protobuf {
class MessageLite;
}

namespace vlp::proto {

// Sizes of the fixed-size repeated fields.
inline constexpr int kDistortionCoefficients = 5;  // k1 k2 p1 p2 k3
inline constexpr int kRotationElements = 9;        // 3x3 row-major
inline constexpr int kTranslationElements = 3;
inline constexpr int kCovarianceElements = 36;     // 6x6 row-major
// A building name on the wire (the same bound as the map-file format's).
inline constexpr std::size_t kMaxBuildingNameBytes = 256;
// LEDs a single fix may name; a solver never uses more than a frame shows.
inline constexpr int kMaxLedIdsPerPosition = 256;

// ---- camera and mount -------------------------------------------------------

v1::CameraModel ToProto(const CameraModel& camera);
// Checks sizes (width and height within the core's limits, 5 distortion
// coefficients), then core validate(CameraModel).
Expected<CameraModel> FromProto(const v1::CameraModel& camera);

v1::Mount ToProto(const Mount& mount);
// Checks 9 rotation and 3 translation values, then core validate(Mount).
Expected<Mount> FromProto(const v1::Mount& mount);

// ---- LED map ----------------------------------------------------------------

v1::Led ToProto(const Led& led);
// Finite numbers only; the ranges are the map validation's business.
Expected<Led> FromProto(const v1::Led& led);

// `version` is the store's version of this map (0 for an upload).
v1::LedMap ToProto(const LedMap& map, std::uint64_t version = 0);
// A non-empty building name of at most kMaxBuildingNameBytes, at most
// kMaxLedsPerMap LEDs (checked before anything is copied), each LED
// converted, then core validate(LedMap, options). The wire `version` is
// ignored: the store assigns versions.
Expected<LedMap> FromProto(const v1::LedMap& map, const MapValidationOptions& options = {});

// ---- synchronisation policy -------------------------------------------------

v1::SyncPolicy ToProto(SyncPolicy policy);
// SYNC_POLICY_UNSPECIFIED means the server's default, interpolation.
// Values outside the enum (proto3 keeps unknown numbers) are refused.
Expected<SyncPolicy> FromProto(v1::SyncPolicy policy);

// ---- positions ----------------------------------------------------------------

// Where a position came from. The core has separate types for a solved fix
// (PoseFix) and a dead-reckoned estimate (PoseEstimate); the wire names the
// difference with this.
enum class PositionSource {
  kVlp,    // solved from the LEDs of that frame
  kOdom,   // carried forward with odometry since the last fix
  kFused,  // a filter's estimate
};

const char* to_string(PositionSource source);  // "vlp", "odom", "fused"
v1::PositionSource ToProto(PositionSource source);
// UNSPECIFIED and unknown values are refused: a position must say what it is.
Expected<PositionSource> FromProto(v1::PositionSource source);

// The pose part of a Position message. The session-level fields
// (frame_id, sync_gap_ns, map_version, processing_ns) belong to the server
// and are set by it directly on the message.
struct PositionPayload {
  TimeNs t_ns = 0;
  Pose2 pose;  // base_link in map
  Covariance6 covariance = Covariance6::Identity() * kUnobservedVariance;  // REP-103 order
  PositionSource source = PositionSource::kVlp;
  std::vector<std::uint32_t> led_ids;
};

// Writes t_ns, x/y/z/yaw, covariance (row-major), source and led_ids into
// `out`, leaving its other fields as they are.
void ToProto(const PositionPayload& payload, v1::Position* out);
// Finite pose, 36 finite covariance values with a symmetric matrix and a
// non-negative diagonal, a known source, at most kMaxLedIdsPerPosition ids.
Expected<PositionPayload> FromProto(const v1::Position& position);

// ---- bytes ------------------------------------------------------------------

// Serialises a message body, refusing one larger than max_body_bytes
// (kLimitExceeded, checked before the buffer is allocated).
Expected<std::string> serialize(const google::protobuf::MessageLite& message,
                                std::size_t max_body_bytes = kAbsoluteMaxBodyBytes);

// Parses `bytes` into `message`: kParseError (the wire's
// RESULT_CODE_MALFORMED_MESSAGE) naming the type and length if the bytes are
// not that message, kLimitExceeded if they exceed kAbsoluteMaxBodyBytes.
Status parse_into(std::span<const std::uint8_t> bytes, google::protobuf::MessageLite& message);

template <typename Message>
Expected<Message> parse(std::span<const std::uint8_t> bytes) {
  Message message;
  if (Status status = parse_into(bytes, message); !status.ok()) return status.error();
  return message;
}

}  // namespace vlp::proto
