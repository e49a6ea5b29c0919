// What a connection may spend before a credential is accepted
// (server/handshake_budget.h): messages of any kind count, bodies over
// 64 KiB are refused from the header, and a few wrong credentials close it.
#include "server/handshake_budget.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(HandshakeBudget, EveryMessageCountsAndTheLastAllowedIsFatal) {
  HandshakeBudget b;
  for (int i = 1; i < kMaxMessagesBeforeHandshake; ++i) {
    EXPECT_FALSE(b.admit(16)) << i;
    EXPECT_FALSE(b.exhausted()) << i;
  }
  EXPECT_FALSE(b.admit(16));
  EXPECT_TRUE(b.exhausted());
  const auto refusal = b.admit(16);
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->code, v1::RESULT_CODE_HANDSHAKE_REQUIRED);
  EXPECT_TRUE(refusal->fatal);
}

TEST(HandshakeBudget, ABodyOverTheLimitIsRefusedFromItsHeader) {
  HandshakeBudget b;
  EXPECT_FALSE(b.admit(kMaxBodyBytesBeforeHandshake));
  const auto refusal = b.admit(kMaxBodyBytesBeforeHandshake + 1);
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->code, v1::RESULT_CODE_MESSAGE_TOO_LARGE);
  EXPECT_TRUE(refusal->fatal);
  EXPECT_NE(refusal->message.find("65537"), std::string::npos) << refusal->message;
}

TEST(HandshakeBudget, AfterAuthenticationNothingCounts) {
  HandshakeBudget b;
  b.authenticated();
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(b.admit(4u << 20));
  EXPECT_FALSE(b.exhausted());
}

TEST(HandshakeBudget, TheLastWrongCredentialIsFatal) {
  HandshakeBudget b;
  for (int i = 1; i < kMaxCredentialFailuresPerConnection; ++i) EXPECT_FALSE(b.credential_failed());
  EXPECT_TRUE(b.credential_failed());
  EXPECT_EQ(b.credential_failures(), kMaxCredentialFailuresPerConnection);
}

}  // namespace
}  // namespace vlp::server
