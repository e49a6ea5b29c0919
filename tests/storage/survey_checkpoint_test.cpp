// The store's survey checkpoints (migration 4): header, poses, frames and
// lights round-trip exactly across a reopen; appends add to what is there;
// a flush is one transaction (a clash in its last row leaves nothing of it);
// a drop removes every row of the survey; a new survey replaces a stale
// checkpoint of its building; a checkpoint whose rows do not fit together is
// refused by name; and a writer killed with SIGKILL in the middle of its
// flushes leaves a file that passes PRAGMA integrity_check and holds whole
// flushes only.
#include <csignal>
#include <random>

#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "storage/map_store.h"
#include "tests/storage/temp_dir.h"

namespace vlp::storage {
namespace {

using testing::TempDir;

std::unique_ptr<MapStore> open(const std::filesystem::path& path) {
  auto store = MapStore::open(path);
  EXPECT_TRUE(store.ok()) << store.error().message;
  return store.ok() ? std::move(*store) : nullptr;
}

CameraModel camera() {
  CameraModel c;
  c.width_px = 1024;
  c.height_px = 768;
  c.fx_px = 800.25;
  c.fy_px = 801.5;
  c.cx_px = 512.125;
  c.cy_px = 383.75;
  c.distortion = {-0.1, 0.01, 0.001, -0.002, 0.0003};
  c.line_time_s = 1.9e-5;
  c.exposure_s = 1e-4;
  return c;
}

SurveyCheckpointHeader header(std::uint64_t id = 5, const std::string& building = "lab-a") {
  SurveyCheckpointHeader h;
  h.survey_id = id;
  h.building = building;
  h.robot_id = "surveyor-1";
  h.owner_key = "token-fnv1a64:0123456789abcdef";
  h.camera = camera();
  h.mount.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  h.mount.translation_m = Eigen::Vector3d(0.1, -0.02, 0.45);
  h.started_unix_ns = 1'700'000'000'000'000'000;
  return h;
}

// Rows numbered from `first`: one pose and one frame each, frame k with k % 3 lights.
SurveyCheckpointAppend rows(const SurveyCheckpointHeader& h, bool create, std::uint64_t first, std::uint64_t count) {
  SurveyCheckpointAppend a;
  a.header = h;
  a.create = create;
  for (std::uint64_t k = first; k < first + count; ++k) {
    const auto t = static_cast<TimeNs>(k) * 33'000'000;
    a.poses.push_back(SurveyPoseRow{t, Pose2{0.01 * static_cast<double>(k), -0.5, 0.0, 0.001 * static_cast<double>(k)}});
    SurveyFrameRow f;
    f.seq = k;
    f.t_ns = t + 1;
    for (std::uint64_t i = 0; i < k % 3; ++i) {
      SurveyLightRow l;
      l.exposure_t_ns = t + 5'000'000 + static_cast<TimeNs>(i);
      l.detection.kind = i == 0 ? LightKind::kModulated : LightKind::kCutOff;
      l.detection.u_px = 100.5 + static_cast<double>(i);
      l.detection.v_px = 200.25;
      l.detection.diameter_px = 31.125;
      l.detection.centre_sigma_px = 0.3;
      l.detection.diameter_sigma_px = 0.4;
      l.detection.period_rows = 12.0625;
      l.detection.frequency_hz = 2000.0 + static_cast<double>(k);
      l.detection.frequency_sigma_hz = 1.25;
      l.detection.confidence = 0.875;
      f.lights.push_back(l);
    }
    a.frames.push_back(f);
  }
  a.last_input_unix_ns = h.started_unix_ns + static_cast<std::int64_t>(first + count);
  return a;
}

Status write(MapStore& store, const std::vector<SurveyCheckpointAppend>& appends,
             const std::vector<std::uint64_t>& drops = {}) {
  return store.write_survey_checkpoints(appends, drops);
}

std::string integrity(const std::filesystem::path& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) return "cannot open";
  std::string result;
  sqlite3_exec(
      db, "PRAGMA integrity_check",
      [](void* out, int, char** values, char**) {
        *static_cast<std::string*>(out) += values[0] ? values[0] : "";
        return 0;
      },
      &result, nullptr);
  sqlite3_close(db);
  return result;
}

TEST(SurveyCheckpoints, RoundTripExactlyAcrossAReopen) {
  TempDir dir;
  const SurveyCheckpointHeader h = header();
  {
    auto store = open(dir / "maps.db");
    ASSERT_TRUE(store);
    ASSERT_TRUE(write(*store, {rows(h, true, 0, 4)}).ok());
    ASSERT_TRUE(write(*store, {rows(h, false, 4, 3)}).ok());
  }
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  auto loaded = store->load_survey_checkpoints();
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->surveys.size(), 1u);
  EXPECT_TRUE(loaded->refused.empty());
  const StoredSurvey& s = loaded->surveys[0];
  EXPECT_EQ(s.header.survey_id, 5u);
  EXPECT_EQ(s.header.building, "lab-a");
  EXPECT_EQ(s.header.robot_id, "surveyor-1");
  EXPECT_EQ(s.header.owner_key, h.owner_key);
  EXPECT_EQ(s.header.camera.distortion, h.camera.distortion);
  EXPECT_EQ(s.header.camera.fx_px, h.camera.fx_px);
  EXPECT_EQ(s.header.camera.line_time_s, h.camera.line_time_s);
  EXPECT_EQ(s.header.mount.rotation, h.mount.rotation);
  EXPECT_EQ(s.header.mount.translation_m, h.mount.translation_m);
  EXPECT_EQ(s.header.started_unix_ns, h.started_unix_ns);
  EXPECT_EQ(s.last_input_unix_ns, h.started_unix_ns + 7);
  const SurveyCheckpointAppend all = rows(h, true, 0, 7);
  ASSERT_EQ(s.poses.size(), 7u);
  ASSERT_EQ(s.frames.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(s.poses[k].t_ns, all.poses[k].t_ns);
    EXPECT_EQ(s.poses[k].base_link_in_map.x_m, all.poses[k].base_link_in_map.x_m);
    EXPECT_EQ(s.poses[k].base_link_in_map.yaw_rad, all.poses[k].base_link_in_map.yaw_rad);
    EXPECT_EQ(s.frames[k].seq, k);
    EXPECT_EQ(s.frames[k].t_ns, all.frames[k].t_ns);
    ASSERT_EQ(s.frames[k].lights.size(), all.frames[k].lights.size()) << k;
    for (std::size_t i = 0; i < s.frames[k].lights.size(); ++i) {
      const Detection& a = s.frames[k].lights[i].detection;
      const Detection& b = all.frames[k].lights[i].detection;
      EXPECT_EQ(s.frames[k].lights[i].exposure_t_ns, all.frames[k].lights[i].exposure_t_ns);
      EXPECT_EQ(a.kind, b.kind);
      EXPECT_EQ(a.u_px, b.u_px);
      EXPECT_EQ(a.diameter_px, b.diameter_px);
      EXPECT_EQ(a.period_rows, b.period_rows);
      EXPECT_EQ(a.frequency_hz, b.frequency_hz);
      EXPECT_EQ(a.frequency_sigma_hz, b.frequency_sigma_hz);
      EXPECT_EQ(a.confidence, b.confidence);
    }
  }
}

TEST(SurveyCheckpoints, AFlushIsOneTransactionAllOrNothing) {
  TempDir dir;
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  const SurveyCheckpointHeader a = header(5, "lab-a");
  const SurveyCheckpointHeader b = header(6, "lab-b");
  ASSERT_TRUE(write(*store, {rows(a, true, 0, 3)}).ok());
  // lab-b's rows are fine, lab-a's clash with a stored pose: nothing of the flush stays.
  const Status clash = write(*store, {rows(b, true, 0, 5), rows(a, false, 2, 2)});
  ASSERT_FALSE(clash.ok());
  EXPECT_EQ(clash.error().code, ErrorCode::kIoError);
  EXPECT_NE(clash.error().message.find("lab-a"), std::string::npos) << clash.error().message;
  auto loaded = store->load_survey_checkpoints();
  ASSERT_TRUE(loaded.ok());
  ASSERT_EQ(loaded->surveys.size(), 1u) << "lab-b's header and rows rolled back with the rest";
  EXPECT_EQ(loaded->surveys[0].poses.size(), 3u);
  // A header out of bounds writes nothing at all.
  SurveyCheckpointHeader bad = header(7, "lab-c");
  bad.robot_id.clear();
  EXPECT_EQ(write(*store, {rows(bad, true, 0, 1)}).error().code, ErrorCode::kInvalidArgument);
}

TEST(SurveyCheckpoints, ADropRemovesEveryRowAndANewSurveyReplacesAStaleOne) {
  TempDir dir;
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  ASSERT_TRUE(write(*store, {rows(header(5, "lab-a"), true, 0, 6), rows(header(6, "lab-b"), true, 0, 2)}).ok());
  ASSERT_TRUE(write(*store, {}, {5}).ok());
  auto loaded = store->load_survey_checkpoints();
  ASSERT_TRUE(loaded.ok());
  ASSERT_EQ(loaded->surveys.size(), 1u);
  EXPECT_EQ(loaded->surveys[0].header.building, "lab-b");
  // A survey of lab-b that the server no longer knows gives way to a new one.
  ASSERT_TRUE(write(*store, {rows(header(9, "lab-b"), true, 0, 1)}).ok());
  loaded = store->load_survey_checkpoints();
  ASSERT_TRUE(loaded.ok());
  ASSERT_EQ(loaded->surveys.size(), 1u);
  EXPECT_EQ(loaded->surveys[0].header.survey_id, 9u);
  EXPECT_EQ(loaded->surveys[0].frames.size(), 1u);
  EXPECT_EQ(integrity(dir / "maps.db"), "ok");
}

TEST(SurveyCheckpoints, ACheckpointWhoseRowsDoNotFitIsRefusedByName) {
  TempDir dir;
  {
    auto store = open(dir / "maps.db");
    ASSERT_TRUE(store);
    ASSERT_TRUE(write(*store, {rows(header(5, "lab-a"), true, 0, 3), rows(header(6, "lab-b"), true, 0, 3)}).ok());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(std::string((dir / "maps.db").string()).c_str(), &db), SQLITE_OK);
  // Frame 2 of lab-a says 2 lights; one goes missing (written by hand, or by a bug).
  ASSERT_EQ(sqlite3_exec(db, "DELETE FROM survey_lights WHERE survey_id = 5 AND frame_seq = 2 AND light = 1", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  auto store = open(dir / "maps.db");
  auto loaded = store->load_survey_checkpoints();
  ASSERT_TRUE(loaded.ok());
  ASSERT_EQ(loaded->surveys.size(), 1u);
  EXPECT_EQ(loaded->surveys[0].header.building, "lab-b");
  ASSERT_EQ(loaded->refused.size(), 1u);
  EXPECT_NE(loaded->refused[0].find("'lab-a'"), std::string::npos) << loaded->refused[0];
  EXPECT_NE(loaded->refused[0].find("frame 2 records 2 lights but 1"), std::string::npos) << loaded->refused[0];
}

// In the child: flush batches of kBatch rows forever; the parent kills it.
constexpr std::uint64_t kBatch = 50;
[[noreturn]] void child_flush_forever(const std::filesystem::path& path) {
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  if (!store.ok()) ::_exit(10);
  const SurveyCheckpointHeader h = header();
  for (std::uint64_t n = 0;; ++n) {
    if (!(*store)->write_survey_checkpoints(std::vector{rows(h, n == 0, n * kBatch, kBatch)}, {}).ok()) ::_exit(12);
  }
}

TEST(SurveyCheckpoints, AKillMidFlushLeavesWholeFlushesOnly) {
  std::mt19937 random(13);
  for (int round = 0; round < 6; ++round) {
    TempDir dir;
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) child_flush_forever(dir / "maps.db");
    ::usleep(100'000 + std::uniform_int_distribution<int>(0, 400'000)(random));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer stopped on its own with " << status;
    EXPECT_EQ(integrity(dir / "maps.db"), "ok");
    auto store = open(dir / "maps.db");
    ASSERT_TRUE(store);
    auto loaded = store->load_survey_checkpoints();
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    EXPECT_TRUE(loaded->refused.empty());
    if (loaded->surveys.empty()) continue;  // killed before the first commit
    const StoredSurvey& s = loaded->surveys[0];
    EXPECT_EQ(s.poses.size() % kBatch, 0u) << "a flush was half-written";
    EXPECT_EQ(s.frames.size(), s.poses.size());
    for (std::size_t k = 0; k < s.frames.size(); ++k) {
      ASSERT_EQ(s.frames[k].seq, k);
      ASSERT_EQ(s.frames[k].lights.size(), k % 3);
    }
    EXPECT_EQ(s.last_input_unix_ns, header().started_unix_ns + static_cast<std::int64_t>(s.poses.size()));
    // And the store goes on from there.
    EXPECT_TRUE(write(*store, {rows(header(), false, s.poses.size(), 1)}).ok());
  }
}

}  // namespace
}  // namespace vlp::storage
