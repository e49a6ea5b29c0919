// max_connections must fit the descriptor limit (server/descriptor_budget.h).
#include "server/descriptor_budget.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(DescriptorBudget, MaxConnectionsPlusTheReserveMustFitTheSoftLimit) {
  EXPECT_TRUE(check_descriptor_budget(1000, 1000 + kReservedDescriptors).ok());
  const Status s = check_descriptor_budget(2000, 1024);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
  // Both figures, and what would fit.
  EXPECT_NE(s.error().message.find("max_connections 2000"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("1024"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find(std::to_string(1024 - kReservedDescriptors)), std::string::npos)
      << s.error().message;
}

TEST(DescriptorBudget, ReadsThisProcesssLimit) {
  const Expected<std::uint64_t> limit = descriptor_soft_limit();
  ASSERT_TRUE(limit.ok()) << limit.error().message;
  EXPECT_GT(*limit, 3u);
}

}  // namespace
}  // namespace vlp::server
