#pragma once
// Who a survey belongs to: the identity its first session authenticated as.
// Only that identity may feed it, and while it runs no other may start a
// survey of the building (survey_registry.h).
//
// Today a robot session authenticates as a robot id that presents the
// server's robot token, so the owner is that pair. The token itself is never
// kept: key() is a fingerprint of it, stored in the survey's checkpoint so
// that ownership survives a restart. When per-building credentials arrive,
// of_session() takes the credential's id instead and the fingerprint goes;
// nothing else changes (the key is an opaque string to everyone else).
//
// Thread safety: a plain value.

#include <string>
#include <string_view>

namespace vlp::server {

class SurveyOwner {
 public:
  // The identity a session's Hello was accepted as.
  static SurveyOwner of_session(std::string robot_id, std::string_view credential);
  // As stored with a checkpoint.
  static SurveyOwner restored(std::string robot_id, std::string key);

  const std::string& robot_id() const { return robot_id_; }
  const std::string& key() const { return key_; }
  bool operator==(const SurveyOwner& other) const = default;

 private:
  SurveyOwner(std::string robot_id, std::string key) : robot_id_(std::move(robot_id)), key_(std::move(key)) {}

  std::string robot_id_;
  std::string key_;
};

}  // namespace vlp::server
