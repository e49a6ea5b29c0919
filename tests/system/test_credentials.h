#pragma once
// Credentials for the in-process system tests: made as the server makes
// them (auth/credential_hash.h) and written into a test's store before its
// server starts, as if an operator had run `vlp-admin credentials make`.
// The same row may go into several stores (a restart onto another file).
#include <string>

#include <gtest/gtest.h>

#include "auth/credential_hash.h"
#include "auth/credential_token.h"
#include "storage/map_store.h"

namespace vlp::testing {

struct TestCredential {
  storage::CredentialRow row;
  std::string token;  // what a client presents
};

inline TestCredential make_test_credential(const std::string& name, auth::Role role, const std::string& building) {
  Expected<auth::NewCredential> made = auth::make_credential(role, building);
  EXPECT_TRUE(made.ok()) << made.error().message;
  TestCredential c;
  if (!made.ok()) return c;
  c.row.key_id = made->token.key_id;
  c.row.name = name;
  c.row.role = auth::to_string(role);
  c.row.building = building;
  c.row.salt_hex = made->salt_hex;
  c.row.hash_hex = made->hash_hex;
  c.token = auth::format_credential(made->token);
  return c;
}

inline void store_credential(storage::MapStore& store, const TestCredential& c) {
  Expected<storage::CredentialRow> added = store.add_credential(c.row);
  EXPECT_TRUE(added.ok()) << added.error().message;
}

}  // namespace vlp::testing
