#include "proto/result_codes.h"

#include <gtest/gtest.h>

namespace vlp::proto {
namespace {

TEST(ResultCodes, ContextDecidesWhatANotFoundMeans) {
  EXPECT_EQ(to_result_code(ErrorCode::kNotFound, ResultContext::kHandshake), v1::RESULT_CODE_UNKNOWN_BUILDING);
  EXPECT_EQ(to_result_code(ErrorCode::kNotFound, ResultContext::kMap), v1::RESULT_CODE_MAP_NOT_FOUND);
  EXPECT_EQ(to_result_code(ErrorCode::kNotFound), v1::RESULT_CODE_INVALID_VALUE);
}

TEST(ResultCodes, InvalidArgumentsByContext) {
  EXPECT_EQ(to_result_code(ErrorCode::kInvalidArgument, ResultContext::kHandshake), v1::RESULT_CODE_INVALID_CAMERA);
  EXPECT_EQ(to_result_code(ErrorCode::kInvalidArgument, ResultContext::kMap), v1::RESULT_CODE_INVALID_MAP);
  EXPECT_EQ(to_result_code(ErrorCode::kInvalidArgument, ResultContext::kSensorData), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_EQ(to_result_code(ErrorCode::kLimitExceeded, ResultContext::kSensorData), v1::RESULT_CODE_IMAGE_TOO_LARGE);
  EXPECT_EQ(to_result_code(ErrorCode::kParseError, ResultContext::kSensorData), v1::RESULT_CODE_BAD_IMAGE);
}

TEST(ResultCodes, ParseErrorIsMalformedMessage) {
  EXPECT_EQ(to_result_code(ErrorCode::kParseError), v1::RESULT_CODE_MALFORMED_MESSAGE);
  EXPECT_EQ(to_result_code(ErrorCode::kParseError, ResultContext::kHandshake), v1::RESULT_CODE_MALFORMED_MESSAGE);
}

TEST(ResultCodes, ContextFreeCodes) {
  for (ResultContext c : {ResultContext::kGeneral, ResultContext::kHandshake, ResultContext::kSensorData,
                          ResultContext::kMap}) {
    EXPECT_EQ(to_result_code(ErrorCode::kOutOfOrder, c), v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER);
    EXPECT_EQ(to_result_code(ErrorCode::kIoError, c), v1::RESULT_CODE_INTERNAL);
    EXPECT_EQ(to_result_code(ErrorCode::kInternal, c), v1::RESULT_CODE_INTERNAL);
    EXPECT_EQ(to_result_code(ErrorCode::kStorageFull, c), v1::RESULT_CODE_STORAGE_FULL);
  }
}

TEST(ResultCodes, NeverMapsToOkOrUnspecifiedOrClientSide) {
  for (int e = 0; e <= static_cast<int>(ErrorCode::kInternal); ++e) {
    for (ResultContext c : {ResultContext::kGeneral, ResultContext::kHandshake, ResultContext::kSensorData,
                            ResultContext::kMap}) {
      const v1::ResultCode r = to_result_code(static_cast<ErrorCode>(e), c);
      EXPECT_NE(r, v1::RESULT_CODE_OK);
      EXPECT_NE(r, v1::RESULT_CODE_UNSPECIFIED);
      EXPECT_FALSE(is_client_side(r)) << to_string(r);
    }
  }
}

TEST(ResultCodes, NamesAreTheProtoNamesAndUnknownNumbersStillPrint) {
  EXPECT_EQ(to_string(v1::RESULT_CODE_MAP_NOT_FOUND), "RESULT_CODE_MAP_NOT_FOUND");
  EXPECT_EQ(to_string(v1::RESULT_CODE_OK), "RESULT_CODE_OK");
  EXPECT_EQ(to_string(static_cast<v1::ResultCode>(999)), "RESULT_CODE_999");
}

TEST(ResultCodes, ClientSideCodes) {
  EXPECT_TRUE(is_client_side(v1::RESULT_CODE_TIMEOUT));
  EXPECT_TRUE(is_client_side(v1::RESULT_CODE_CONNECTION_FAILED));
  EXPECT_TRUE(is_client_side(v1::RESULT_CODE_TLS_FAILED));
  EXPECT_TRUE(is_client_side(v1::RESULT_CODE_CERTIFICATE_REJECTED));
  EXPECT_FALSE(is_client_side(v1::RESULT_CODE_INTERNAL));
  EXPECT_FALSE(is_client_side(v1::RESULT_CODE_STORAGE_FULL));
  EXPECT_FALSE(is_client_side(v1::RESULT_CODE_AUTHENTICATION_FAILED));
}

}  // namespace
}  // namespace vlp::proto
