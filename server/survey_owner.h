#pragma once
// Who a survey belongs to: the identity its first session authenticated as.
// Only that identity may feed it, and while it runs no other may start a
// survey of the building (survey_registry.h); a surveyor credential may
// finish or discard only the surveys it owns (survey_admin.h).
//
// The owner is the robot id with the credential it presented: a stored
// credential by its key id ("credential:<key id>"), the legacy shared robot
// token by a fingerprint of it ("token-fnv1a64:<hex>", never the token). The
// key is stored in the survey's checkpoint so that ownership survives a
// restart; it is an opaque string to everyone but owned_by_credential().
//
// Thread safety: a plain value.

#include <string>
#include <string_view>

namespace vlp::server {

class SurveyOwner {
 public:
  // A session whose Hello was accepted with the stored credential `key_id`.
  static SurveyOwner of_credential(std::string robot_id, std::string_view key_id);
  // A session whose Hello was accepted with the shared robot token `token`.
  static SurveyOwner of_shared_token(std::string robot_id, std::string_view token);
  // As stored with a checkpoint.
  static SurveyOwner restored(std::string robot_id, std::string key);

  const std::string& robot_id() const { return robot_id_; }
  const std::string& key() const { return key_; }
  // Whether the stored credential `key_id` started the survey.
  bool owned_by_credential(std::string_view key_id) const;
  bool operator==(const SurveyOwner& other) const = default;

 private:
  SurveyOwner(std::string robot_id, std::string key) : robot_id_(std::move(robot_id)), key_(std::move(key)) {}

  std::string robot_id_;
  std::string key_;
};

}  // namespace vlp::server
