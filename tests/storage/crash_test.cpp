// A crash at any moment of an upload leaves the old map or the new one.
//
// A child process opens the store and uploads a new map; it is SIGKILLed
// (no destructors, no rollback, no checkpoint: as close to a power cut as a
// test can get without a VM) at each step inside the transaction, or at a
// random moment while it uploads in a loop. The parent then opens the file
// and finds a whole map, old or new, and a store that takes more uploads.
#include <csignal>
#include <random>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "storage/map_store.h"
#include "tests/storage/temp_dir.h"
#include "tests/storage/test_maps.h"

namespace vlp::storage {
namespace {

using testing::expect_same_map;
using testing::grid_map;
using testing::TempDir;

constexpr int kOldLeds = 40;
constexpr int kNewLeds = 90;

LedMap old_map() { return grid_map("lab-a", kOldLeds, 0.0); }
LedMap new_map() { return grid_map("lab-a", kNewLeds, 3.0); }

// In the child: open, upload, die at `kill_at`. Never returns.
[[noreturn]] void child_upload(const std::filesystem::path& path, PutStep kill_at) {
  MapStoreOptions options;
  options.put_step_hook = [kill_at](PutStep step) {
    if (step == kill_at) ::kill(::getpid(), SIGKILL);
  };
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path, options);
  if (!store.ok()) ::_exit(10);
  (void)(*store)->put_map(new_map());
  ::_exit(11);  // only reached if the hook did not fire
}

int wait_for(pid_t pid) {
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  return status;
}

void seed_old_map(const std::filesystem::path& path) {
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  Expected<MapSummary> put = (*store)->put_map(old_map());
  ASSERT_TRUE(put.ok()) << put.error().message;
}

// The file opens and holds exactly the old map at version 1 or exactly the
// new one at version 2; returns which.
enum class Found { kOld, kNew };
Found check_old_or_new(const std::filesystem::path& path) {
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  EXPECT_TRUE(store.ok()) << store.error().message;
  if (!store.ok()) return Found::kOld;
  Expected<VersionedMap> got = (*store)->get_map("lab-a");
  EXPECT_TRUE(got.ok()) << got.error().message;
  if (!got.ok()) return Found::kOld;
  const bool is_new = got->map.leds.size() == static_cast<std::size_t>(kNewLeds);
  expect_same_map(got->map, is_new ? new_map() : old_map());
  EXPECT_EQ(got->version, is_new ? 2u : 1u);
  EXPECT_EQ(*(*store)->map_version("lab-a"), got->version);
  // And the store still works: a further upload gets the next version.
  Expected<MapSummary> next = (*store)->put_map(grid_map("lab-a", 5, 9.0));
  EXPECT_TRUE(next.ok()) << next.error().message;
  if (next.ok()) {
    EXPECT_EQ(next->version, got->version + 1);
  }
  return is_new ? Found::kNew : Found::kOld;
}

class KillDuringPut : public ::testing::TestWithParam<PutStep> {};

TEST_P(KillDuringPut, LeavesTheOldMapOrTheNewOneWhole) {
  TempDir dir;
  const auto path = dir / "maps.db";
  seed_old_map(path);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) child_upload(path, GetParam());
  const int status = wait_for(pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
  ASSERT_EQ(WTERMSIG(status), SIGKILL);

  const Found found = check_old_or_new(path);
  // Before the commit the new map must not be visible at all; after it, it
  // must be there although the process never closed the file.
  EXPECT_EQ(found, GetParam() == PutStep::kCommitted ? Found::kNew : Found::kOld);
}

INSTANTIATE_TEST_SUITE_P(EveryStep, KillDuringPut,
                         ::testing::Values(PutStep::kTransactionBegun, PutStep::kOldVersionRetired,
                                           PutStep::kVersionRecorded, PutStep::kHalfLedsWritten,
                                           PutStep::kAllLedsWritten, PutStep::kCommitted));

TEST(KillAtRandom, WhileUploadingInALoop) {
  // Uploads alternate between the two maps; killed at a random moment the
  // file must hold one of them whole.
  std::mt19937 random(12345);
  std::uniform_int_distribution<int> delay_us(0, 30000);
  for (int round = 0; round < 8; ++round) {
    TempDir dir;
    const auto path = dir / "maps.db";
    seed_old_map(path);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
      if (!store.ok()) ::_exit(10);
      for (int i = 0;; ++i) (void)(*store)->put_map(i % 2 == 0 ? new_map() : old_map());
    }
    ::usleep(static_cast<useconds_t>(5000 + delay_us(random)));
    ::kill(pid, SIGKILL);
    const int status = wait_for(pid);
    ASSERT_TRUE(WIFSIGNALED(status));

    Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    Expected<VersionedMap> got = (*store)->get_map("lab-a");
    ASSERT_TRUE(got.ok()) << got.error().message;
    // Version v was upload v-1 of the loop (v=1 the seed): odd versions
    // hold the old map, even ones the new.
    const bool is_new = got->version % 2 == 0;
    expect_same_map(got->map, is_new ? new_map() : old_map());
  }
}

}  // namespace
}  // namespace vlp::storage
