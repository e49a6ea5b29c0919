#include "core/expected.h"

namespace vlp {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kParseError: return "parse error";
    case ErrorCode::kOutOfOrder: return "out of order";
    case ErrorCode::kNotFound: return "not found";
    case ErrorCode::kLimitExceeded: return "limit exceeded";
    case ErrorCode::kNoSolution: return "no solution";
    case ErrorCode::kIoError: return "i/o error";
    case ErrorCode::kInternal: return "internal error";
    case ErrorCode::kStorageFull: return "storage full";
  }
  return "unknown error";
}

}  // namespace vlp
