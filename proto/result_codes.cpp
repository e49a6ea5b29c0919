#include "proto/result_codes.h"

#include <string>

namespace vlp::proto {

v1::ResultCode to_result_code(ErrorCode code, ResultContext context) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      switch (context) {
        case ResultContext::kHandshake: return v1::RESULT_CODE_INVALID_CAMERA;
        case ResultContext::kMap: return v1::RESULT_CODE_INVALID_MAP;
        case ResultContext::kGeneral:
        case ResultContext::kSensorData: return v1::RESULT_CODE_INVALID_VALUE;
      }
      break;
    case ErrorCode::kParseError:
      switch (context) {
        case ResultContext::kSensorData: return v1::RESULT_CODE_BAD_IMAGE;
        case ResultContext::kMap: return v1::RESULT_CODE_INVALID_MAP;
        case ResultContext::kGeneral:
        case ResultContext::kHandshake: return v1::RESULT_CODE_MALFORMED_MESSAGE;
      }
      break;
    case ErrorCode::kOutOfOrder: return v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER;
    case ErrorCode::kNotFound:
      switch (context) {
        case ResultContext::kHandshake: return v1::RESULT_CODE_UNKNOWN_BUILDING;
        case ResultContext::kMap: return v1::RESULT_CODE_MAP_NOT_FOUND;
        case ResultContext::kGeneral:
        case ResultContext::kSensorData: return v1::RESULT_CODE_INVALID_VALUE;
      }
      break;
    case ErrorCode::kLimitExceeded:
      switch (context) {
        case ResultContext::kSensorData: return v1::RESULT_CODE_IMAGE_TOO_LARGE;
        case ResultContext::kMap: return v1::RESULT_CODE_INVALID_MAP;
        case ResultContext::kGeneral:
        case ResultContext::kHandshake: return v1::RESULT_CODE_MESSAGE_TOO_LARGE;
      }
      break;
    case ErrorCode::kNoSolution: return v1::RESULT_CODE_INVALID_VALUE;
    case ErrorCode::kIoError:
    case ErrorCode::kInternal: return v1::RESULT_CODE_INTERNAL;
    case ErrorCode::kStorageFull: return v1::RESULT_CODE_STORAGE_FULL;
  }
  return v1::RESULT_CODE_INTERNAL;
}

std::string to_string(v1::ResultCode code) {
  if (v1::ResultCode_IsValid(static_cast<int>(code))) return v1::ResultCode_Name(code);
  return "RESULT_CODE_" + std::to_string(static_cast<int>(code));
}

bool is_client_side(v1::ResultCode code) {
  switch (code) {
    case v1::RESULT_CODE_CONNECTION_FAILED:
    case v1::RESULT_CODE_NOT_CONNECTED:
    case v1::RESULT_CODE_TIMEOUT:
    case v1::RESULT_CODE_QUEUE_FULL:
    case v1::RESULT_CODE_INVALID_ARGUMENT:
    case v1::RESULT_CODE_TLS_FAILED:
    case v1::RESULT_CODE_CERTIFICATE_REJECTED: return true;
    default: return false;
  }
}

}  // namespace vlp::proto
