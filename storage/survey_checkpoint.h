#pragma once
// The values of a survey's checkpoint in the store (schema migration 4:
// surveys, survey_poses, survey_frames, survey_lights): who started it with
// which camera and mount, then its SLAM poses and its frames' decoded
// lights, exactly as the server's survey took them in. A survey restored
// from them is the survey that was checkpointed (server/survey_state.h), so
// a restart costs no more than the input since the last flush.
//
// Thread safety: plain values.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/detection.h"
#include "core/pose.h"

namespace vlp::storage {

// The owner key (server/survey_owner.h) is a short fingerprint, never a secret.
inline constexpr std::size_t kMaxSurveyOwnerKeyBytes = 128;
// As many lights as one frame may hold (calibration's kMaxLightsPerFrame is
// lower); a stored frame beyond it is corrupt.
inline constexpr std::size_t kMaxStoredLightsPerFrame = 4096;

struct SurveyCheckpointHeader {
  std::uint64_t survey_id = 0;  // >= 1, given by the server; unique in the file
  std::string building;
  std::string robot_id;
  std::string owner_key;
  CameraModel camera;
  Mount mount;
  std::int64_t started_unix_ns = 0;
};

struct SurveyPoseRow {
  TimeNs t_ns = 0;
  Pose2 base_link_in_map;
};

struct SurveyLightRow {
  TimeNs exposure_t_ns = 0;
  Detection detection;  // led_id is not kept: a survey has no map
};

struct SurveyFrameRow {
  std::uint64_t seq = 0;  // the frame's place in the survey's arrival order
  TimeNs t_ns = 0;
  std::vector<SurveyLightRow> lights;
};

// What one flush adds to one survey's checkpoint. With `create` the header
// is written first, replacing any older checkpoint of the same building
// (a survey that ended without its checkpoint being dropped).
struct SurveyCheckpointAppend {
  SurveyCheckpointHeader header;
  bool create = false;
  std::vector<SurveyPoseRow> poses;    // increasing t_ns, after any stored
  std::vector<SurveyFrameRow> frames;  // increasing seq, after any stored
  std::int64_t last_input_unix_ns = 0;
};

// A whole checkpoint as loaded at start-up.
struct StoredSurvey {
  SurveyCheckpointHeader header;
  std::vector<SurveyPoseRow> poses;    // by t_ns
  std::vector<SurveyFrameRow> frames;  // by seq
  std::int64_t last_input_unix_ns = 0;
};

// Every checkpoint of a file as loaded at start-up (MapStore::
// load_survey_checkpoints): the whole ones, and why each other was refused.
struct LoadedSurveys {
  std::vector<StoredSurvey> surveys;
  std::vector<std::string> refused;
};

}  // namespace vlp::storage
