// Surveys that last, without sockets or SQLite: a survey's checkpoint
// batches (the header until it is stored, then only what is new; input that
// arrives while a flush writes waits for the next), a survey rebuilt from
// its rows is the one that was checkpointed, the checkpointer's flushes
// through a recording MapSource (a failed flush forgets nothing, an ended
// survey's checkpoint is dropped), restore at start-up (idle ones dropped),
// idle expiry, and ownership by robot id and credential.
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/survey_checkpointer.h"
#include "server/survey_registry.h"
#include "server/survey_state.h"
#include "tests/core/solver_test_scene.h"

namespace vlp::server {
namespace {

constexpr std::int64_t kSecondNs = 1'000'000'000;

SurveyOwner owner(const std::string& robot = "r1", const std::string& credential = "token") {
  return SurveyOwner::of_shared_token(robot, credential);
}

SurveyJoin joining(const std::string& building, const std::string& robot, std::uint64_t session,
                   const std::string& credential = "token") {
  return SurveyJoin{building, owner(robot, credential), test::scene_camera(), Mount{}, session};
}

FrameObservation frame(TimeNs t_ns, std::size_t lights, double frequency_hz = 2000.0) {
  FrameObservation o;
  o.t_ns = t_ns;
  for (std::size_t i = 0; i < lights; ++i) {
    DecodedLight l;
    l.detection.kind = LightKind::kModulated;
    l.detection.u_px = 300.0 + 10.0 * static_cast<double>(i);
    l.detection.v_px = 240.0;
    l.detection.diameter_px = 40.0;
    l.detection.period_rows = 12.5;
    l.detection.frequency_hz = frequency_hz + static_cast<double>(i);
    l.detection.frequency_sigma_hz = 1.5;
    l.detection.confidence = 0.9;
    l.exposure_t_ns = t_ns + 7'000'000;
    o.lights.push_back(l);
  }
  return o;
}

// Feeds a survey a drive: poses every 50 ms along x, a frame every 100 ms.
void drive(SurveyState& survey, std::uint64_t session, int from, int to) {
  for (int i = from; i < to; ++i) {
    const TimeNs t_ns = std::int64_t{i} * 50'000'000;
    ASSERT_TRUE(survey.add_slam_pose(session, t_ns, Pose2{0.05 * i, 0.0, 0.0, 0.0}).ok());
    if (i % 2 == 0) {
      ASSERT_TRUE(survey.add_frame(session, frame(t_ns, 1 + static_cast<std::size_t>(i % 3))).ok());
    }
  }
}

std::shared_ptr<SurveyState> make_survey(SurveyEnvironment environment = {}) {
  auto s = SurveyState::create(SurveyState::Identity{7, "lab", owner()}, test::scene_camera(), Mount{}, environment);
  EXPECT_TRUE(s.ok()) << s.error().message;
  (*s)->attach(1);
  return *s;
}

// What a store would hold after the batches: their rows, in order.
storage::StoredSurvey stored_from(const std::vector<storage::SurveyCheckpointAppend>& batches) {
  storage::StoredSurvey s;
  for (const auto& b : batches) {
    if (b.create) s.header = b.header;
    s.poses.insert(s.poses.end(), b.poses.begin(), b.poses.end());
    s.frames.insert(s.frames.end(), b.frames.begin(), b.frames.end());
    s.last_input_unix_ns = b.last_input_unix_ns;
  }
  return s;
}

TEST(SurveyCheckpointBatch, HeaderUntilStoredThenOnlyWhatIsNew) {
  auto survey = make_survey();
  auto empty = survey->checkpoint_batch();
  ASSERT_TRUE(empty.has_value()) << "a new survey's header is written even before its first input";
  EXPECT_TRUE(empty->create);
  EXPECT_EQ(empty->header.survey_id, 7u);
  EXPECT_EQ(empty->header.building, "lab");
  EXPECT_EQ(empty->header.robot_id, "r1");
  EXPECT_EQ(empty->header.owner_key, owner().key());
  drive(*survey, 1, 0, 10);
  auto first = survey->checkpoint_batch();
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(first->create);
  EXPECT_EQ(first->poses.size(), 10u);
  EXPECT_EQ(first->frames.size(), 5u);
  EXPECT_EQ(first->frames[1].seq, 1u);
  EXPECT_EQ(first->frames[1].lights.size(), 3u);  // frame i=2 has 1 + 2 % 3 lights
  // Input that arrives while the flush writes waits for the next one.
  drive(*survey, 1, 10, 14);
  survey->checkpoint_committed(*first);
  auto second = survey->checkpoint_batch();
  ASSERT_TRUE(second.has_value());
  EXPECT_FALSE(second->create);
  EXPECT_EQ(second->poses.size(), 4u);
  EXPECT_EQ(second->poses.front().t_ns, std::int64_t{10} * 50'000'000);
  EXPECT_EQ(second->frames.size(), 2u);
  EXPECT_EQ(second->frames.front().seq, 5u);
  survey->checkpoint_committed(*second);
  EXPECT_FALSE(survey->checkpoint_batch().has_value()) << "nothing new";
  survey->end(SurveyState::Ending::kDiscarded);
  EXPECT_FALSE(survey->checkpoint_batch().has_value()) << "an ended survey writes nothing";
}

TEST(SurveyCheckpointBatch, ARestoredSurveyIsTheOneThatWasCheckpointed) {
  auto survey = make_survey();
  std::vector<storage::SurveyCheckpointAppend> batches;
  for (int part = 0; part < 3; ++part) {
    drive(*survey, 1, part * 40, part * 40 + 40);
    batches.push_back(*survey->checkpoint_batch());
    survey->checkpoint_committed(batches.back());
  }
  auto restored = SurveyState::restore(stored_from(batches));
  ASSERT_TRUE(restored.ok()) << restored.error().message;
  const SurveyProgress a = survey->progress();
  const SurveyProgress b = (*restored)->progress();
  EXPECT_EQ(b.status.frames, a.status.frames);
  EXPECT_EQ(b.status.detections, a.status.detections);
  EXPECT_EQ(b.status.modulated_with_pose, a.status.modulated_with_pose);
  EXPECT_EQ(b.status.poses, a.status.poses);
  EXPECT_EQ(b.status.first_pose_t_ns, a.status.first_pose_t_ns);
  EXPECT_EQ(b.status.last_frame_t_ns, a.status.last_frame_t_ns);
  EXPECT_EQ(b.status.frequencies_hz, a.status.frequencies_hz);
  EXPECT_DOUBLE_EQ(b.distance_driven_m, a.distance_driven_m);
  EXPECT_EQ(b.held_bytes, a.held_bytes);
  EXPECT_TRUE(b.restored);
  EXPECT_FALSE(b.robot_connected) << "no session feeds it until its robot is back";
  EXPECT_EQ((*restored)->owner(), owner());
  EXPECT_FALSE((*restored)->checkpoint_batch().has_value()) << "all of it is stored already";

  // It goes on where it was: order across the restart, frame numbers after the stored ones.
  (*restored)->attach(9);
  EXPECT_EQ((*restored)->add_slam_pose(9, 0, Pose2{}).error().code, ErrorCode::kOutOfOrder);
  ASSERT_TRUE((*restored)->add_frame(9, frame(std::int64_t{200} * 50'000'000, 1)).ok());
  auto next = (*restored)->checkpoint_batch();
  ASSERT_TRUE(next.has_value());
  EXPECT_FALSE(next->create);
  ASSERT_EQ(next->frames.size(), 1u);
  EXPECT_EQ(next->frames.front().seq, a.status.frames);
}

// A MapSource that keeps what the checkpointer writes, and can fail.
class RecordingSource final : public MapSource {
 public:
  Expected<std::vector<MapVersionInfo>> list() override { return std::vector<MapVersionInfo>{}; }
  Expected<VersionedMap> get(const std::string& building) override {
    return make_error(ErrorCode::kNotFound, building);
  }
  Expected<MapVersionInfo> put(const LedMap& map) override { return MapVersionInfo{map.building, 1, 0, 0}; }
  Status remove(const std::string&) override { return Status::Ok(); }
  Expected<storage::LoadedSurveys> load_surveys() override { return loaded; }
  Status save_surveys(std::span<const storage::SurveyCheckpointAppend> appends,
                      std::span<const std::uint64_t> dropped) override {
    if (fail) return make_error(ErrorCode::kIoError, "disk full");
    saved.insert(saved.end(), appends.begin(), appends.end());
    dropped_ids.insert(dropped_ids.end(), dropped.begin(), dropped.end());
    return Status::Ok();
  }

  bool fail = false;
  std::vector<storage::SurveyCheckpointAppend> saved;
  std::vector<std::uint64_t> dropped_ids;
  storage::LoadedSurveys loaded;
};

class SurveyCheckpointerTest : public ::testing::Test {
 protected:
  SurveyCheckpointerTest()
      : source(std::make_shared<RecordingSource>()),
        maps(source),
        budget(1u << 30, 1u << 30),
        surveys(SurveyEnvironment{&budget, [this] { return now_ns; }}),
        checkpointer(surveys, maps, metrics) {}

  std::shared_ptr<SurveyState> join(const std::string& building, const std::string& robot, std::uint64_t session) {
    auto joined = surveys.join(joining(building, robot, session));
    EXPECT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(joined));
    return std::holds_alternative<std::shared_ptr<SurveyState>>(joined) ? std::get<0>(joined) : nullptr;
  }

  std::int64_t now_ns = 1'700'000'000 * kSecondNs;
  std::shared_ptr<RecordingSource> source;
  MapRegistry maps;
  Metrics metrics;
  SurveyBudget budget;
  SurveyRegistry surveys;
  SurveyCheckpointer checkpointer;
};

TEST_F(SurveyCheckpointerTest, FlushWritesEverySurveyOnceAndAFailedFlushForgetsNothing) {
  auto lab = join("lab", "r1", 1);
  auto hall = join("hall", "r2", 2);
  drive(*lab, 1, 0, 6);
  drive(*hall, 2, 0, 2);
  source->fail = true;
  EXPECT_FALSE(checkpointer.flush().ok());
  EXPECT_EQ(metrics.survey_checkpoint_failures.load(), 1u);
  source->fail = false;
  Expected<SurveyFlushStats> flushed = checkpointer.flush();
  ASSERT_TRUE(flushed.ok()) << flushed.error().message;
  EXPECT_EQ(flushed->surveys, 2u);
  EXPECT_EQ(flushed->poses, 8u);
  EXPECT_EQ(flushed->frames, 4u);
  ASSERT_EQ(source->saved.size(), 2u);
  EXPECT_TRUE(source->saved[0].create && source->saved[1].create);
  EXPECT_NE(source->saved[0].header.survey_id, source->saved[1].header.survey_id);
  Expected<SurveyFlushStats> idle = checkpointer.flush();
  ASSERT_TRUE(idle.ok());
  EXPECT_EQ(idle->surveys, 0u);
  EXPECT_EQ(source->saved.size(), 2u) << "nothing new, nothing written";

  surveys.end(lab, SurveyState::Ending::kUploaded);
  ASSERT_TRUE(checkpointer.flush().ok());
  ASSERT_EQ(source->dropped_ids.size(), 1u);
  EXPECT_EQ(source->dropped_ids[0], lab->survey_id());
}

TEST_F(SurveyCheckpointerTest, RestoreResumesCheckpointsAndDropsThoseIdleTooLong) {
  auto original = make_survey();
  drive(*original, 1, 0, 20);
  storage::StoredSurvey fresh = stored_from({*original->checkpoint_batch()});
  fresh.last_input_unix_ns = now_ns - 10 * kSecondNs;
  storage::StoredSurvey stale = fresh;
  stale.header.survey_id = 8;
  stale.header.building = "old";
  stale.last_input_unix_ns = now_ns - 7200 * kSecondNs;
  source->loaded.surveys = {fresh, stale};
  source->loaded.refused = {"survey 3 of 'broken': frame 4 records 2 lights but 1 are stored"};

  Expected<SurveyRestoreStats> restored = checkpointer.restore(now_ns, 3600 * kSecondNs);
  ASSERT_TRUE(restored.ok()) << restored.error().message;
  EXPECT_EQ(restored->restored, 1u);
  EXPECT_EQ(restored->expired, 1u);
  ASSERT_EQ(restored->refused.size(), 1u);
  EXPECT_EQ(source->dropped_ids, std::vector<std::uint64_t>{8});
  auto lab = surveys.find("lab");
  ASSERT_NE(lab, nullptr);
  EXPECT_EQ(surveys.find("old"), nullptr);
  EXPECT_EQ(lab->progress().status.poses, 20u);
  EXPECT_TRUE(lab->progress().restored);
  EXPECT_EQ(budget.used_bytes(), lab->progress().held_bytes);

  // Its robot, with the credential it started with, carries on; another may not.
  auto denied = surveys.join(joining("lab", "r1", 5, "another token"));
  ASSERT_TRUE(std::holds_alternative<Refusal>(denied));
  EXPECT_EQ(std::get<Refusal>(denied).code, v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_NE(std::get<Refusal>(denied).message.find("another credential"), std::string::npos)
      << std::get<Refusal>(denied).message;
  auto back = join("lab", "r1", 6);
  EXPECT_EQ(back, lab);
  EXPECT_TRUE(lab->progress().robot_connected);
  // A new survey never reuses a stored id.
  auto other = join("other", "r3", 7);
  EXPECT_GT(other->survey_id(), 8u);
}

TEST_F(SurveyCheckpointerTest, IdleSurveysExpireAndTheirCheckpointsAreDropped) {
  auto lab = join("lab", "r1", 1);
  auto hall = join("hall", "r2", 2);
  ASSERT_TRUE(checkpointer.flush().ok());
  now_ns += 50 * kSecondNs;
  ASSERT_TRUE(hall->add_slam_pose(2, 1, Pose2{}).ok());  // hall had input 50 s later
  now_ns += 20 * kSecondNs;
  auto expired = surveys.expire_idle(now_ns, 60 * kSecondNs);
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0], lab);
  EXPECT_EQ(surveys.find("lab"), nullptr);
  EXPECT_NE(surveys.find("hall"), nullptr);
  const Status refused = lab->add_slam_pose(1, 5, Pose2{});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("closed after too long without input"), std::string::npos)
      << refused.error().message;
  ASSERT_TRUE(checkpointer.flush().ok());
  EXPECT_EQ(source->dropped_ids, std::vector<std::uint64_t>{lab->survey_id()});
}

TEST(SurveyOwner, TheSharedTokensKeyIsAFingerprintNotTheToken) {
  const SurveyOwner a = SurveyOwner::of_shared_token("r1", "secret-token");
  EXPECT_EQ(a, SurveyOwner::of_shared_token("r1", "secret-token"));
  EXPECT_FALSE(a == SurveyOwner::of_shared_token("r1", "other-token"));
  EXPECT_FALSE(a == SurveyOwner::of_shared_token("r2", "secret-token"));
  EXPECT_EQ(a.key().find("secret"), std::string::npos) << a.key();
  EXPECT_EQ(SurveyOwner::restored("r1", a.key()), a) << "ownership survives a restart";
}

TEST(SurveyOwner, AStoredCredentialOwnsByItsKeyId) {
  const SurveyOwner a = SurveyOwner::of_credential("r1", "0123456789abcdef");
  EXPECT_EQ(a, SurveyOwner::of_credential("r1", "0123456789abcdef"));
  EXPECT_FALSE(a == SurveyOwner::of_credential("r1", "fedcba9876543210"));
  EXPECT_FALSE(a == SurveyOwner::of_credential("r2", "0123456789abcdef"));
  EXPECT_TRUE(a.owned_by_credential("0123456789abcdef"));
  EXPECT_FALSE(a.owned_by_credential("fedcba9876543210"));
  EXPECT_FALSE(a.owned_by_credential(""));
  EXPECT_FALSE(SurveyOwner::of_shared_token("r1", "0123456789abcdef").owned_by_credential("0123456789abcdef"));
  EXPECT_TRUE(SurveyOwner::restored("r1", a.key()).owned_by_credential("0123456789abcdef"))
      << "ownership survives a restart";
}

}  // namespace
}  // namespace vlp::server
