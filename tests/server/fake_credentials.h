#pragma once
// An in-memory credential source for unit tests of who may do what
// (credential_authenticator_test.cpp, http_auth_test.cpp): the store's rows
// without the store, and a switch that makes every read fail.
#include <map>
#include <mutex>
#include <string>

#include <gtest/gtest.h>

#include "auth/credential_hash.h"
#include "auth/credential_token.h"
#include "server/credential_source.h"

namespace vlp::server::test_support {

class FakeCredentials final : public CredentialSource {
 public:
  Expected<storage::CredentialRow> add(const storage::CredentialRow& row) override {
    std::lock_guard lock(mutex_);
    rows_[row.key_id] = row;
    return row;
  }
  Expected<std::optional<storage::CredentialRow>> find(std::string_view key_id) override {
    std::lock_guard lock(mutex_);
    if (fail_) return make_error(ErrorCode::kIoError, "disk on fire");
    const auto it = rows_.find(std::string(key_id));
    if (it == rows_.end()) return std::optional<storage::CredentialRow>();
    return std::optional<storage::CredentialRow>(it->second);
  }
  Expected<std::vector<storage::CredentialRow>> list() override {
    std::lock_guard lock(mutex_);
    std::vector<storage::CredentialRow> out;
    for (const auto& [k, r] : rows_) out.push_back(r);
    return out;
  }
  Expected<storage::CredentialRow> revoke(std::string_view name) override {
    std::lock_guard lock(mutex_);
    for (auto& [k, r] : rows_) {
      if (r.name == name) {
        r.revoked_unix_ns = 42;
        return r;
      }
    }
    return make_error(ErrorCode::kNotFound, "no such");
  }
  Expected<std::uint64_t> revoked_count() override { return std::uint64_t{0}; }
  Expected<std::vector<std::string>> revoked_keys() override { return std::vector<std::string>(); }

  // Makes a credential and returns its token.
  std::string make(const std::string& name, auth::Role role, const std::string& building) {
    Expected<auth::NewCredential> c = auth::make_credential(role, building);
    EXPECT_TRUE(c.ok());
    storage::CredentialRow row{c->token.key_id, name, auth::to_string(role), building, c->salt_hex, c->hash_hex, 1, 0};
    EXPECT_TRUE(add(row).ok());
    return auth::format_credential(c->token);
  }
  void set_failing(bool fail) { fail_ = fail; }

 private:
  std::mutex mutex_;
  std::map<std::string, storage::CredentialRow> rows_;
  bool fail_ = false;
};

}  // namespace vlp::server::test_support
