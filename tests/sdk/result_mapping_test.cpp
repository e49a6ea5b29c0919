#include "sdk/src/result_mapping.h"

#include <cctype>
#include <set>
#include <string>

#include <gtest/gtest.h>

namespace vlp::sdk::internal {
namespace {

// RESULT_CODE_UNKNOWN_BUILDING -> kUnknownBuilding
std::string sdk_name_of(const std::string& proto_name) {
  const std::string prefix = "RESULT_CODE_";
  std::string out = "k";
  bool upper = true;
  for (char c : proto_name.substr(prefix.size())) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? c : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    upper = false;
  }
  return out;
}

TEST(ResultMapping, EveryWireCodeMapsBothWaysWithTheSameName) {
  const auto* descriptor = vlp::v1::ResultCode_descriptor();
  ASSERT_EQ(descriptor->value_count(), kResultCount) << "Result and ResultCode differ in length";
  std::set<Result> seen;
  for (int i = 0; i < descriptor->value_count(); ++i) {
    const auto* value = descriptor->value(i);
    const auto code = static_cast<vlp::v1::ResultCode>(value->number());
    const Result result = from_proto(code);
    EXPECT_EQ(to_proto(result), code) << value->name();
    EXPECT_EQ(enumerator_name(result), sdk_name_of(value->name())) << value->name();
    EXPECT_TRUE(seen.insert(result).second) << value->name() << " maps to a Result already taken";
  }
}

TEST(ResultMapping, EveryResultMapsToAWireCode) {
  for (int i = 0; i < kResultCount; ++i) {
    const auto result = static_cast<Result>(i);
    EXPECT_TRUE(vlp::v1::ResultCode_IsValid(to_proto(result))) << enumerator_name(result);
    EXPECT_EQ(from_proto(to_proto(result)), result);
  }
}

TEST(ResultMapping, UnknownWireCodesBecomeUnspecified) {
  // proto3 enums are open: a newer server may send a code we do not know.
  EXPECT_EQ(from_proto(static_cast<vlp::v1::ResultCode>(999)), Result::kUnspecified);
  EXPECT_EQ(from_proto(static_cast<vlp::v1::ResultCode>(-1)), Result::kUnspecified);
}

TEST(ResultMapping, ToStringDescribesEveryResult) {
  std::set<std::string> texts;
  for (int i = 0; i < kResultCount; ++i) {
    const std::string text = to_string(static_cast<Result>(i));
    EXPECT_FALSE(text.empty());
    EXPECT_TRUE(texts.insert(text).second) << text << " is used twice";
  }
  EXPECT_STREQ(to_string(Result::kUnknownBuilding), "unknown building");
}

}  // namespace
}  // namespace vlp::sdk::internal
