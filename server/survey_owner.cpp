#include "server/survey_owner.h"

#include <cstdint>
#include <cstdio>

namespace vlp::server {
namespace {

constexpr std::string_view kCredentialPrefix = "credential:";

// FNV-1a, 64 bits: an equality key for "the same token", stable across
// builds (std::hash is not). It does not protect the token: that sits in the
// server's configuration in the clear already, and the store is as private.
std::string fingerprint(std::string_view credential) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : std::string_view("vlp-survey-owner:")) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  for (const char c : credential) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char text[32];
  std::snprintf(text, sizeof text, "token-fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return text;
}

}  // namespace

SurveyOwner SurveyOwner::of_credential(std::string robot_id, std::string_view key_id) {
  return SurveyOwner(std::move(robot_id), std::string(kCredentialPrefix) + std::string(key_id));
}

SurveyOwner SurveyOwner::of_shared_token(std::string robot_id, std::string_view token) {
  return SurveyOwner(std::move(robot_id), fingerprint(token));
}

bool SurveyOwner::owned_by_credential(std::string_view key_id) const {
  return !key_id.empty() && key_ == std::string(kCredentialPrefix) + std::string(key_id);
}

SurveyOwner SurveyOwner::restored(std::string robot_id, std::string key) {
  return SurveyOwner(std::move(robot_id), std::move(key));
}

}  // namespace vlp::server
