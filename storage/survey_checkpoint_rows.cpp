// MapStore's survey checkpoints (schema migration 4): the surveys table and
// its poses, frames and lights. Kept apart from the maps' code in
// map_store.cpp. A flush is one transaction however many surveys it writes,
// so a kill -9 in the middle of one leaves the previous flush whole.
#include <cstdint>
#include <map>
#include <string>

#include "storage/map_store.h"
#include "storage/sqlite_statement.h"

namespace vlp::storage {
namespace {

using StepResult = Statement::StepResult;

Error at(const std::filesystem::path& path, const Error& error) {
  return Error{error.code, path.string() + ": " + error.message};
}

Status check_header(const SurveyCheckpointHeader& h) {
  if (h.survey_id == 0 || h.survey_id > static_cast<std::uint64_t>(INT64_MAX)) {
    return make_error(ErrorCode::kInvalidArgument, "survey id " + std::to_string(h.survey_id) + " is outside 1..2^63-1");
  }
  if (Status s = validate_building_name(h.building); !s) return s;
  if (h.robot_id.empty() || h.robot_id.size() > kMaxRobotIdBytes) {
    return make_error(ErrorCode::kInvalidArgument, "survey robot id of " + std::to_string(h.robot_id.size()) +
                                                       " bytes is outside 1.." + std::to_string(kMaxRobotIdBytes));
  }
  if (h.owner_key.size() > kMaxSurveyOwnerKeyBytes) {
    return make_error(ErrorCode::kInvalidArgument, "survey owner key of " + std::to_string(h.owner_key.size()) +
                                                       " bytes is longer than " +
                                                       std::to_string(kMaxSurveyOwnerKeyBytes));
  }
  return Status::Ok();
}

constexpr std::string_view kInsertSurvey =
    "INSERT INTO surveys (id, building, robot_id, owner_key, width_px, height_px, fx_px, fy_px, cx_px, cy_px, "
    "k1, k2, p1, p2, k3, line_time_s, exposure_s, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx_m, ty_m, tz_m, "
    "started_unix_ns, last_input_unix_ns) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, "
    "?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29, ?30, ?31)";

Status insert_header(sqlite3* db, const SurveyCheckpointHeader& h, std::int64_t last_input_unix_ns) {
  // A checkpoint the server no longer holds (its survey ended while the
  // drop could not be written) gives way to the building's new survey.
  Expected<Statement> stale = Statement::prepare(db, "DELETE FROM surveys WHERE building = ?1 OR id = ?2");
  if (!stale.ok()) return stale.error();
  if (Status s = stale->bind_all(std::string_view(h.building), static_cast<std::int64_t>(h.survey_id)); !s) return s;
  if (Status s = stale->run(); !s) return s;
  Expected<Statement> insert = Statement::prepare(db, kInsertSurvey);
  if (!insert.ok()) return insert.error();
  const CameraModel& c = h.camera;
  const Eigen::Matrix3d& r = h.mount.rotation;
  const Eigen::Vector3d& t = h.mount.translation_m;
  Status bound = insert->bind_all(
      static_cast<std::int64_t>(h.survey_id), std::string_view(h.building), std::string_view(h.robot_id),
      std::string_view(h.owner_key), static_cast<std::int64_t>(c.width_px), static_cast<std::int64_t>(c.height_px),
      c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3],
      c.distortion[4], c.line_time_s, c.exposure_s, r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
      r(2, 1), r(2, 2), t[0], t[1], t[2], h.started_unix_ns, last_input_unix_ns);
  if (!bound) return bound;
  return insert->run();
}

// The prepared statements of one flush, reused for every row.
struct AppendStatements {
  Statement touch;
  Statement pose;
  Statement frame;
  Statement light;
};

Expected<AppendStatements> prepare_appends(sqlite3* db) {
  auto touch = Statement::prepare(db, "UPDATE surveys SET last_input_unix_ns = ?2 WHERE id = ?1");
  if (!touch.ok()) return touch.error();
  auto pose = Statement::prepare(
      db, "INSERT INTO survey_poses (survey_id, t_ns, x_m, y_m, z_m, yaw_rad) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  if (!pose.ok()) return pose.error();
  auto frame =
      Statement::prepare(db, "INSERT INTO survey_frames (survey_id, seq, t_ns, lights) VALUES (?1, ?2, ?3, ?4)");
  if (!frame.ok()) return frame.error();
  auto light = Statement::prepare(
      db,
      "INSERT INTO survey_lights (survey_id, frame_seq, light, exposure_t_ns, kind, u_px, v_px, diameter_px, "
      "centre_sigma_px, diameter_sigma_px, period_rows, frequency_hz, frequency_sigma_hz, confidence) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
  if (!light.ok()) return light.error();
  return AppendStatements{std::move(*touch), std::move(*pose), std::move(*frame), std::move(*light)};
}

Status append(AppendStatements& st, const SurveyCheckpointAppend& a) {
  const auto id = static_cast<std::int64_t>(a.header.survey_id);
  st.touch.reset();
  if (Status s = st.touch.bind_all(id, a.last_input_unix_ns); !s) return s;
  if (Status s = st.touch.run(); !s) return s;
  for (const SurveyPoseRow& p : a.poses) {
    st.pose.reset();
    const Pose2& q = p.base_link_in_map;
    if (Status s = st.pose.bind_all(id, p.t_ns, q.x_m, q.y_m, q.z_m, q.yaw_rad); !s) return s;
    if (Status s = st.pose.run(); !s) return s;
  }
  for (const SurveyFrameRow& f : a.frames) {
    st.frame.reset();
    const auto seq = static_cast<std::int64_t>(f.seq);
    if (Status s = st.frame.bind_all(id, seq, f.t_ns, static_cast<std::int64_t>(f.lights.size())); !s) return s;
    if (Status s = st.frame.run(); !s) return s;
    for (std::size_t i = 0; i < f.lights.size(); ++i) {
      const Detection& d = f.lights[i].detection;
      st.light.reset();
      Status bound = st.light.bind_all(id, seq, static_cast<std::int64_t>(i), f.lights[i].exposure_t_ns,
                                       static_cast<std::int64_t>(d.kind), d.u_px, d.v_px, d.diameter_px,
                                       d.centre_sigma_px, d.diameter_sigma_px, d.period_rows, d.frequency_hz,
                                       d.frequency_sigma_hz, d.confidence);
      if (!bound) return bound;
      if (Status s = st.light.run(); !s) return s;
    }
  }
  return Status::Ok();
}

Expected<std::map<std::int64_t, StoredSurvey>> load_headers(sqlite3* db) {
  auto select = Statement::prepare(
      db,
      "SELECT id, building, robot_id, owner_key, width_px, height_px, fx_px, fy_px, cx_px, cy_px, k1, k2, p1, p2, "
      "k3, line_time_s, exposure_s, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx_m, ty_m, tz_m, "
      "started_unix_ns, last_input_unix_ns FROM surveys ORDER BY id");
  if (!select.ok()) return select.error();
  std::map<std::int64_t, StoredSurvey> out;
  for (;;) {
    Expected<StepResult> row = select->step();
    if (!row.ok()) return row.error();
    if (*row != StepResult::kRow) break;
    StoredSurvey s;
    SurveyCheckpointHeader& h = s.header;
    int i = 0;
    const std::int64_t id = select->column_int64(i++);
    h.survey_id = static_cast<std::uint64_t>(id);
    h.building = select->column_text(i++);
    h.robot_id = select->column_text(i++);
    h.owner_key = select->column_text(i++);
    h.camera.width_px = static_cast<int>(select->column_int64(i++));
    h.camera.height_px = static_cast<int>(select->column_int64(i++));
    h.camera.fx_px = select->column_double(i++);
    h.camera.fy_px = select->column_double(i++);
    h.camera.cx_px = select->column_double(i++);
    h.camera.cy_px = select->column_double(i++);
    for (double& k : h.camera.distortion) k = select->column_double(i++);
    h.camera.line_time_s = select->column_double(i++);
    h.camera.exposure_s = select->column_double(i++);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) h.mount.rotation(r, c) = select->column_double(i++);
    }
    for (int k = 0; k < 3; ++k) h.mount.translation_m[k] = select->column_double(i++);
    h.started_unix_ns = select->column_int64(i++);
    s.last_input_unix_ns = select->column_int64(i++);
    out.emplace(id, std::move(s));
  }
  return out;
}

Status load_poses(sqlite3* db, std::map<std::int64_t, StoredSurvey>& surveys) {
  auto select =
      Statement::prepare(db, "SELECT survey_id, t_ns, x_m, y_m, z_m, yaw_rad FROM survey_poses ORDER BY survey_id, t_ns");
  if (!select.ok()) return select.error();
  for (;;) {
    Expected<StepResult> row = select->step();
    if (!row.ok()) return row.error();
    if (*row != StepResult::kRow) return Status::Ok();
    auto it = surveys.find(select->column_int64(0));
    if (it == surveys.end()) continue;  // the foreign key forbids it; nothing to attach it to
    it->second.poses.push_back(SurveyPoseRow{
        select->column_int64(1),
        Pose2{select->column_double(2), select->column_double(3), select->column_double(4), select->column_double(5)}});
  }
}

// Frames and their lights, joined in one pass: both ordered by (survey, seq).
Status load_frames(sqlite3* db, std::map<std::int64_t, StoredSurvey>& surveys,
                   std::map<std::int64_t, std::string>& broken) {
  auto frames = Statement::prepare(db, "SELECT survey_id, seq, t_ns, lights FROM survey_frames ORDER BY survey_id, seq");
  if (!frames.ok()) return frames.error();
  auto lights = Statement::prepare(
      db,
      "SELECT survey_id, frame_seq, light, exposure_t_ns, kind, u_px, v_px, diameter_px, centre_sigma_px, "
      "diameter_sigma_px, period_rows, frequency_hz, frequency_sigma_hz, confidence FROM survey_lights "
      "ORDER BY survey_id, frame_seq, light");
  if (!lights.ok()) return lights.error();
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<SurveyLightRow>> by_frame;
  for (;;) {
    Expected<StepResult> row = lights->step();
    if (!row.ok()) return row.error();
    if (*row != StepResult::kRow) break;
    SurveyLightRow l;
    l.exposure_t_ns = lights->column_int64(3);
    const std::int64_t kind = lights->column_int64(4);
    l.detection.kind = static_cast<LightKind>(kind);
    l.detection.u_px = lights->column_double(5);
    l.detection.v_px = lights->column_double(6);
    l.detection.diameter_px = lights->column_double(7);
    l.detection.centre_sigma_px = lights->column_double(8);
    l.detection.diameter_sigma_px = lights->column_double(9);
    l.detection.period_rows = lights->column_double(10);
    l.detection.frequency_hz = lights->column_double(11);
    l.detection.frequency_sigma_hz = lights->column_double(12);
    l.detection.confidence = lights->column_double(13);
    by_frame[{lights->column_int64(0), lights->column_int64(1)}].push_back(l);
  }
  for (;;) {
    Expected<StepResult> row = frames->step();
    if (!row.ok()) return row.error();
    if (*row != StepResult::kRow) return Status::Ok();
    const std::int64_t id = frames->column_int64(0);
    auto it = surveys.find(id);
    if (it == surveys.end()) continue;
    SurveyFrameRow f;
    f.seq = static_cast<std::uint64_t>(frames->column_int64(1));
    f.t_ns = frames->column_int64(2);
    const std::int64_t count = frames->column_int64(3);
    auto found = by_frame.find({id, frames->column_int64(1)});
    if (found != by_frame.end()) f.lights = std::move(found->second);
    if (count < 0 || static_cast<std::size_t>(count) > kMaxStoredLightsPerFrame ||
        f.lights.size() != static_cast<std::size_t>(count)) {
      broken.emplace(id, "frame " + std::to_string(f.seq) + " records " + std::to_string(count) + " lights but " +
                             std::to_string(f.lights.size()) + " are stored");
      continue;
    }
    it->second.frames.push_back(std::move(f));
  }
}

}  // namespace

Status MapStore::write_survey_checkpoints(std::span<const SurveyCheckpointAppend> appends,
                                          std::span<const std::uint64_t> dropped_survey_ids) {
  for (const SurveyCheckpointAppend& a : appends) {
    if (Status s = check_header(a.header); !s) return s;
  }
  if (appends.empty() && dropped_survey_ids.empty()) return Status::Ok();
  std::lock_guard lock(mutex_);
  Expected<Transaction> transaction = Transaction::begin(db_, Transaction::Mode::kImmediate);
  if (!transaction.ok()) return at(path_, transaction.error());
  if (!dropped_survey_ids.empty()) {
    Expected<Statement> drop = Statement::prepare(db_, "DELETE FROM surveys WHERE id = ?1");
    if (!drop.ok()) return at(path_, drop.error());
    for (const std::uint64_t id : dropped_survey_ids) {
      drop->reset();
      if (Status s = drop->bind(1, static_cast<std::int64_t>(id)); !s) return at(path_, s.error());
      if (Status s = drop->run(); !s) return at(path_, s.error());
    }
  }
  for (const SurveyCheckpointAppend& a : appends) {
    if (!a.create) continue;
    if (Status s = insert_header(db_, a.header, a.last_input_unix_ns); !s) return at(path_, s.error());
  }
  Expected<AppendStatements> statements = prepare_appends(db_);
  if (!statements.ok()) return at(path_, statements.error());
  for (const SurveyCheckpointAppend& a : appends) {
    // A primary-key clash (a pose or frame already stored) fails the whole
    // flush: the server's rows are in arrival order and never repeat.
    if (Status s = append(*statements, a); !s) {
      return at(path_, Error{s.error().code, "survey " + std::to_string(a.header.survey_id) + " of '" +
                                                 a.header.building + "': " + s.error().message});
    }
  }
  if (Status s = transaction->commit(); !s.ok()) return at(path_, s.error());
  return Status::Ok();
}

Expected<LoadedSurveys> MapStore::load_survey_checkpoints() {
  std::lock_guard lock(mutex_);
  // One read transaction: headers, poses and frames from one snapshot.
  Expected<Transaction> transaction = Transaction::begin(db_, Transaction::Mode::kDeferred);
  if (!transaction.ok()) return at(path_, transaction.error());
  Expected<std::map<std::int64_t, StoredSurvey>> surveys = load_headers(db_);
  if (!surveys.ok()) return at(path_, surveys.error());
  if (Status s = load_poses(db_, *surveys); !s) return at(path_, s.error());
  std::map<std::int64_t, std::string> broken;
  if (Status s = load_frames(db_, *surveys, broken); !s) return at(path_, s.error());
  LoadedSurveys out;
  for (auto& [id, survey] : *surveys) {
    std::string why;
    if (auto b = broken.find(id); b != broken.end()) why = b->second;
    if (why.empty()) {
      if (Status s = validate(survey.header.camera); !s) why = "camera: " + s.error().message;
    }
    if (why.empty()) {
      if (Status s = validate(survey.header.mount); !s) why = "mount: " + s.error().message;
    }
    if (!why.empty()) {
      out.refused.push_back(path_.string() + ": survey " + std::to_string(id) + " of '" + survey.header.building +
                            "': " + why);
      continue;
    }
    out.surveys.push_back(std::move(survey));
  }
  return out;
}

}  // namespace vlp::storage
