#pragma once
// vlp.v1.ResultCode <-> Result, one to one (the enum orders are the same by
// construction; result_mapping_test walks the protobuf descriptor to keep
// it so).

#include <vlp/result.h>

#include "vlp/v1/common.pb.h"

namespace vlp::sdk::internal {

Result from_proto(vlp::v1::ResultCode code);
vlp::v1::ResultCode to_proto(Result result);
// The enumerator's name as written in result.h, e.g. "kUnknownBuilding".
const char* enumerator_name(Result result);
// to_string(Result): a short English description.
const char* result_text(Result result);
// Every Result, in declaration order.
inline constexpr int kResultCount = static_cast<int>(Result::kStorageFull) + 1;

}  // namespace vlp::sdk::internal
