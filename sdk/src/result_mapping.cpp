#include "sdk/src/result_mapping.h"

#include <array>

namespace vlp::sdk::internal {

namespace {

struct Row {
  Result result;
  vlp::v1::ResultCode code;
  const char* name;
  const char* text;
};

// One row per code, in the order of common.proto and result.h.
constexpr std::array<Row, kResultCount> kRows{{
    {Result::kUnspecified, vlp::v1::RESULT_CODE_UNSPECIFIED, "kUnspecified", "unspecified"},
    {Result::kOk, vlp::v1::RESULT_CODE_OK, "kOk", "ok"},
    {Result::kBadMagic, vlp::v1::RESULT_CODE_BAD_MAGIC, "kBadMagic", "bad magic bytes"},
    {Result::kUnsupportedVersion, vlp::v1::RESULT_CODE_UNSUPPORTED_VERSION, "kUnsupportedVersion",
     "unsupported protocol version"},
    {Result::kMessageTooLarge, vlp::v1::RESULT_CODE_MESSAGE_TOO_LARGE, "kMessageTooLarge", "message too large"},
    {Result::kUnknownMessageType, vlp::v1::RESULT_CODE_UNKNOWN_MESSAGE_TYPE, "kUnknownMessageType",
     "unknown message type"},
    {Result::kMalformedMessage, vlp::v1::RESULT_CODE_MALFORMED_MESSAGE, "kMalformedMessage", "malformed message"},
    {Result::kTruncatedMessage, vlp::v1::RESULT_CODE_TRUNCATED_MESSAGE, "kTruncatedMessage", "truncated message"},
    {Result::kHandshakeRequired, vlp::v1::RESULT_CODE_HANDSHAKE_REQUIRED, "kHandshakeRequired",
     "handshake required"},
    {Result::kAlreadyHandshaken, vlp::v1::RESULT_CODE_ALREADY_HANDSHAKEN, "kAlreadyHandshaken",
     "already handshaken"},
    {Result::kAuthenticationFailed, vlp::v1::RESULT_CODE_AUTHENTICATION_FAILED, "kAuthenticationFailed",
     "authentication failed"},
    {Result::kUnknownBuilding, vlp::v1::RESULT_CODE_UNKNOWN_BUILDING, "kUnknownBuilding", "unknown building"},
    {Result::kInvalidCamera, vlp::v1::RESULT_CODE_INVALID_CAMERA, "kInvalidCamera", "invalid camera"},
    {Result::kTooManyConnections, vlp::v1::RESULT_CODE_TOO_MANY_CONNECTIONS, "kTooManyConnections",
     "too many connections"},
    {Result::kIdleTimeout, vlp::v1::RESULT_CODE_IDLE_TIMEOUT, "kIdleTimeout", "idle timeout"},
    {Result::kShuttingDown, vlp::v1::RESULT_CODE_SHUTTING_DOWN, "kShuttingDown", "server shutting down"},
    {Result::kBadImage, vlp::v1::RESULT_CODE_BAD_IMAGE, "kBadImage", "bad image"},
    {Result::kImageTooLarge, vlp::v1::RESULT_CODE_IMAGE_TOO_LARGE, "kImageTooLarge", "image too large"},
    {Result::kInvalidValue, vlp::v1::RESULT_CODE_INVALID_VALUE, "kInvalidValue", "invalid value"},
    {Result::kTimestampOutOfOrder, vlp::v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER, "kTimestampOutOfOrder",
     "timestamp out of order"},
    {Result::kFrameDropped, vlp::v1::RESULT_CODE_FRAME_DROPPED, "kFrameDropped", "frame dropped"},
    {Result::kInvalidMap, vlp::v1::RESULT_CODE_INVALID_MAP, "kInvalidMap", "invalid map"},
    {Result::kMapNotFound, vlp::v1::RESULT_CODE_MAP_NOT_FOUND, "kMapNotFound", "map not found"},
    {Result::kPermissionDenied, vlp::v1::RESULT_CODE_PERMISSION_DENIED, "kPermissionDenied", "permission denied"},
    {Result::kConnectionFailed, vlp::v1::RESULT_CODE_CONNECTION_FAILED, "kConnectionFailed", "connection failed"},
    {Result::kNotConnected, vlp::v1::RESULT_CODE_NOT_CONNECTED, "kNotConnected", "not connected"},
    {Result::kTimeout, vlp::v1::RESULT_CODE_TIMEOUT, "kTimeout", "timeout"},
    {Result::kQueueFull, vlp::v1::RESULT_CODE_QUEUE_FULL, "kQueueFull", "queue full"},
    {Result::kInvalidArgument, vlp::v1::RESULT_CODE_INVALID_ARGUMENT, "kInvalidArgument", "invalid argument"},
    {Result::kInternal, vlp::v1::RESULT_CODE_INTERNAL, "kInternal", "internal error"},
    {Result::kSurveyFull, vlp::v1::RESULT_CODE_SURVEY_FULL, "kSurveyFull", "survey full"},
    {Result::kSessionReplaced, vlp::v1::RESULT_CODE_SESSION_REPLACED, "kSessionReplaced",
     "session replaced by the robot's new connection"},
    {Result::kTlsFailed, vlp::v1::RESULT_CODE_TLS_FAILED, "kTlsFailed", "TLS handshake failed"},
    {Result::kCertificateRejected, vlp::v1::RESULT_CODE_CERTIFICATE_REJECTED, "kCertificateRejected",
     "certificate rejected"},
    {Result::kStorageFull, vlp::v1::RESULT_CODE_STORAGE_FULL, "kStorageFull", "the server's store is full"},
}};

constexpr bool rows_in_order() {
  for (int i = 0; i < kResultCount; ++i) {
    if (static_cast<int>(kRows[static_cast<std::size_t>(i)].result) != i) return false;
    if (static_cast<int>(kRows[static_cast<std::size_t>(i)].code) != i) return false;
  }
  return true;
}
static_assert(rows_in_order(), "kRows must list every Result and ResultCode in order");

const Row* row_of(Result result) {
  const int i = static_cast<int>(result);
  if (i < 0 || i >= kResultCount) return nullptr;
  return &kRows[static_cast<std::size_t>(i)];
}

}  // namespace

Result from_proto(vlp::v1::ResultCode code) {
  const int i = static_cast<int>(code);
  // A newer server may send a code this SDK does not know yet.
  if (i < 0 || i >= kResultCount) return Result::kUnspecified;
  return kRows[static_cast<std::size_t>(i)].result;
}

vlp::v1::ResultCode to_proto(Result result) {
  const Row* row = row_of(result);
  return row != nullptr ? row->code : vlp::v1::RESULT_CODE_UNSPECIFIED;
}

const char* enumerator_name(Result result) {
  const Row* row = row_of(result);
  return row != nullptr ? row->name : "?";
}

const char* result_text(Result result) {
  const Row* row = row_of(result);
  return row != nullptr ? row->text : "unknown result";
}

}  // namespace vlp::sdk::internal

namespace vlp::sdk {

const char* to_string(Result result) { return internal::result_text(result); }

}  // namespace vlp::sdk
