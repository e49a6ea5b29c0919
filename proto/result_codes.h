#pragma once
// From core errors to the wire's ResultCode, and result codes as text.
//
// A core ErrorCode says what kind of thing went wrong; which ResultCode a
// peer should see also depends on what was being done (a kNotFound while
// handling a Hello is an unknown building, while fetching a map it is a
// missing map). The context makes that explicit instead of every caller
// keeping its own switch.
//
// Thread safety: pure functions; safe from any thread.

#include <string>

#include "core/expected.h"
#include "vlp/v1/common.pb.h"

namespace vlp::proto {

enum class ResultContext {
  kGeneral,     // anything not listed below
  kHandshake,   // validating a Hello (camera, mount, building)
  kSensorData,  // Frame, Yaw, Odometry, SlamPose
  kMap,         // map put / get / delete
};

// | ErrorCode        | kGeneral         | kHandshake       | kSensorData            | kMap          |
// |------------------|------------------|------------------|------------------------|---------------|
// | kInvalidArgument | INVALID_VALUE    | INVALID_CAMERA   | INVALID_VALUE          | INVALID_MAP   |
// | kParseError      | MALFORMED_MESSAGE| MALFORMED_MESSAGE| BAD_IMAGE              | INVALID_MAP   |
// | kOutOfOrder      | TIMESTAMP_OUT_OF_ORDER (all contexts)                                     |
// | kNotFound        | INVALID_VALUE    | UNKNOWN_BUILDING | INVALID_VALUE          | MAP_NOT_FOUND |
// | kLimitExceeded   | MESSAGE_TOO_LARGE| MESSAGE_TOO_LARGE| IMAGE_TOO_LARGE        | INVALID_MAP   |
// | kNoSolution      | INVALID_VALUE (all contexts)                                              |
// | kIoError         | INTERNAL (all contexts)                                                   |
// | kInternal        | INTERNAL (all contexts)                                                   |
v1::ResultCode to_result_code(ErrorCode code, ResultContext context = ResultContext::kGeneral);

// The name as in common.proto ("RESULT_CODE_MAP_NOT_FOUND"), or
// "RESULT_CODE_<n>" for a number this build does not know (proto3 enums are
// open, so a newer peer may send one).
std::string to_string(v1::ResultCode code);

// True for the codes only a client produces (CONNECTION_FAILED,
// NOT_CONNECTED, TIMEOUT, QUEUE_FULL, INVALID_ARGUMENT, TLS_FAILED,
// CERTIFICATE_REJECTED); a server never sends them. INTERNAL may come from either side.
bool is_client_side(v1::ResultCode code);

}  // namespace vlp::proto
