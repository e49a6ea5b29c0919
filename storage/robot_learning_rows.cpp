// MapStore's robot_learning table (schema migration 3): one row per robot of
// a building with what its localizer learnt about it (core/robot_localizer.h
// RobotLearning). Kept apart from the maps' code in map_store.cpp.
#include <algorithm>
#include <string>

#include "storage/map_store.h"
#include "storage/sqlite_statement.h"

namespace vlp::storage {
namespace {

Status check_names(std::string_view building, std::string_view robot_id) {
  if (Status s = validate_building_name(building); !s) return s;
  if (robot_id.empty() || robot_id.size() > kMaxRobotIdBytes)
    return make_error(ErrorCode::kInvalidArgument, "robot id of " + std::to_string(robot_id.size()) +
                                                       " bytes is outside 1.." + std::to_string(kMaxRobotIdBytes));
  return Status::Ok();
}

Error at(const std::filesystem::path& path, const Error& error) {
  return Error{error.code, path.string() + ": " + error.message};
}

}  // namespace

constexpr std::string_view kUpsert =
    "INSERT INTO robot_learning (building, robot_id, info_00, info_01, info_02, info_11, info_12, info_22, "
    "vector_0, vector_1, vector_2, mount_fixes, yaw_bias_rad, yaw_bias_fixes, updated_unix_ns) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15) "
    "ON CONFLICT (building, robot_id) DO UPDATE SET info_00 = excluded.info_00, info_01 = excluded.info_01, "
    "info_02 = excluded.info_02, info_11 = excluded.info_11, info_12 = excluded.info_12, "
    "info_22 = excluded.info_22, vector_0 = excluded.vector_0, vector_1 = excluded.vector_1, "
    "vector_2 = excluded.vector_2, mount_fixes = excluded.mount_fixes, yaw_bias_rad = excluded.yaw_bias_rad, "
    "yaw_bias_fixes = excluded.yaw_bias_fixes, updated_unix_ns = excluded.updated_unix_ns";

Status MapStore::put_robot_learning(std::string_view building, std::string_view robot_id,
                                    const RobotLearning& learning) {
  const RobotLearningRow row{std::string(building), std::string(robot_id), learning};
  return put_robot_learnings(std::span<const RobotLearningRow>(&row, 1));
}

Status MapStore::put_robot_learnings(std::span<const RobotLearningRow> rows) {
  for (const RobotLearningRow& r : rows) {
    if (Status s = check_names(r.building, r.robot_id); !s) return s;
    if (Status s = validate(r.learning); !s) {
      return make_error(s.error().code, "learning of robot '" + r.robot_id + "' in '" + r.building +
                                            "': " + s.error().message);
    }
  }
  if (rows.empty()) return Status::Ok();
  std::lock_guard lock(mutex_);
  Expected<Transaction> transaction = Transaction::begin(db_, Transaction::Mode::kImmediate);
  if (!transaction.ok()) return at(path_, transaction.error());
  Expected<Statement> upsert = Statement::prepare(db_, kUpsert);
  if (!upsert.ok()) return at(path_, upsert.error());
  const std::int64_t now = now_unix_ns();
  for (const RobotLearningRow& r : rows) {
    const Eigen::Matrix3d& a = r.learning.mount.information;
    const Eigen::Vector3d& v = r.learning.mount.information_vector;
    upsert->reset();
    Status bound = upsert->bind_all(std::string_view(r.building), std::string_view(r.robot_id), a(0, 0), a(0, 1),
                                    a(0, 2), a(1, 1), a(1, 2), a(2, 2), v[0], v[1], v[2],
                                    static_cast<std::int64_t>(r.learning.mount.fixes_used), r.learning.yaw_bias_rad,
                                    static_cast<std::int64_t>(r.learning.yaw_bias_fixes), now);
    if (!bound.ok()) return at(path_, bound.error());
    if (Status s = upsert->run(); !s.ok()) return at(path_, s.error());
  }
  if (Status s = transaction->commit(); !s.ok()) return at(path_, s.error());
  return Status::Ok();
}

Expected<std::optional<RobotLearning>> MapStore::get_robot_learning(std::string_view building,
                                                                    std::string_view robot_id) {
  if (Status s = check_names(building, robot_id); !s) return s.error();
  std::lock_guard lock(mutex_);
  Expected<Statement> select = Statement::prepare(
      db_,
      "SELECT info_00, info_01, info_02, info_11, info_12, info_22, vector_0, vector_1, vector_2, mount_fixes, "
      "yaw_bias_rad, yaw_bias_fixes FROM robot_learning WHERE building = ?1 AND robot_id = ?2");
  if (!select.ok()) return at(path_, select.error());
  if (Status s = select->bind_all(building, robot_id); !s.ok()) return at(path_, s.error());
  Expected<Statement::StepResult> row = select->step();
  if (!row.ok()) return at(path_, row.error());
  if (*row != Statement::StepResult::kRow) return std::optional<RobotLearning>();
  RobotLearning l;
  Eigen::Matrix3d& a = l.mount.information;
  a(0, 0) = select->column_double(0);
  a(0, 1) = a(1, 0) = select->column_double(1);
  a(0, 2) = a(2, 0) = select->column_double(2);
  a(1, 1) = select->column_double(3);
  a(1, 2) = a(2, 1) = select->column_double(4);
  a(2, 2) = select->column_double(5);
  l.mount.information_vector = Eigen::Vector3d(select->column_double(6), select->column_double(7),
                                               select->column_double(8));
  constexpr std::int64_t kMaxFixes = 1'000'000'000;
  const std::int64_t mount_fixes = select->column_int64(9);
  const std::int64_t yaw_fixes = select->column_int64(11);
  l.mount.fixes_used = static_cast<int>(std::min(mount_fixes, kMaxFixes));
  l.yaw_bias_rad = select->column_double(10);
  l.yaw_bias_fixes = static_cast<int>(std::min(yaw_fixes, kMaxFixes));
  if (Status s = validate(l); !s) {
    return make_error(ErrorCode::kInvalidArgument, path_.string() + ": stored learning of robot '" +
                                                       std::string(robot_id) + "' in '" + std::string(building) +
                                                       "': " + s.error().message);
  }
  return std::optional<RobotLearning>(std::move(l));
}

}  // namespace vlp::storage
