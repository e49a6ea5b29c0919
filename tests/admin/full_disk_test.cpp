// Issue 13's fault test: the disk fills up during a map upload. The store
// lives on a tmpfs of its own, filled to the last byte after the first
// upload; the second upload must fail with a clear error, leave the first
// map whole and current, and the server must keep serving; once space is
// back, uploads work again. Needs root to mount the tmpfs (CI runs as root);
// skipped with a message where the mount is refused.
#include <sys/mount.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "recording/map_file.h"
#include "tests/admin/admin_processes.h"

namespace {

using ::testing::HasSubstr;
using vlp::admin::testing::AdminRun;
using vlp::admin::testing::ServerProcess;
using vlp::admin::testing::TempDir;
using vlp::admin::testing::admin;

const std::string kData = VLP_TEST_DATA_DIR;
const std::string kBootstrapToken = "full-disk-bootstrap-admin-token";
constexpr const char* kTmpfsSize = "size=4m";

// A tmpfs mounted for the test, unmounted after it.
class SmallDisk {
 public:
  explicit SmallDisk(const std::filesystem::path& at) : path_(at) {
    std::filesystem::create_directories(path_);
    if (::mount("tmpfs", path_.c_str(), "tmpfs", 0, kTmpfsSize) == 0) {
      mounted_ = true;
    } else {
      why_ = std::strerror(errno);
    }
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  const std::filesystem::path& path() const { return path_; }

  // Writes a file until the disk refuses a byte more.
  void fill(const std::filesystem::path& file) {
    std::ofstream out(file, std::ios::binary);
    const std::vector<char> block(4096, 'x');
    while (out.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
    out.clear();
    for (int i = 0; i < 4096 && out.put('x'); ++i) out.flush();
  }

 private:
  std::filesystem::path path_;
  bool mounted_ = false;
  std::string why_;
};

TEST(FullDisk, AnUploadOntoAFullDiskFailsClearlyAndTheOldMapStaysWhole) {
  TempDir dir("vlp-full-disk-");
  SmallDisk disk(dir.path() / "disk");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.why() << "); run as root";
  // The log stays off the small disk, so the server can still say why.
  ServerProcess server(dir.path(), kBootstrapToken, {"--database", (disk.path() / "maps.db").string()});
  ASSERT_GT(server.port(), 0) << "vlp-server did not start; see " << dir.path() / "server.log";
  ASSERT_FALSE(server.admin_credential().empty()) << server.last_make().err;
  const auto run = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server.address(), "--token", server.admin_credential(), "--timeout-s", "10"});
    return admin(dir.path(), std::move(args));
  };
  AdminRun r = run({"map", "upload", kData + "/lab-a.json"});
  ASSERT_EQ(r.code, 0) << r.err;

  disk.fill(disk.path() / "filler");
  r = run({"map", "upload", kData + "/lab-a.json"});
  EXPECT_NE(r.code, 0) << "an upload onto a full disk cannot succeed: " << r.out;
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_STORAGE_FULL")) << "its own code, not INTERNAL";
  EXPECT_THAT(r.err, HasSubstr("full")) << "the error says the disk is full";
  std::fprintf(stderr, "the upload onto the full disk: %s", r.err.c_str());

  // The first map is whole and still the current one; the server serves.
  const std::filesystem::path downloaded = dir.path() / "downloaded.json";
  r = run({"map", "download", "lab-a", "-o", downloaded.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  vlp::Expected<vlp::LedMap> original = vlp::read_map_file(kData + "/lab-a.json");
  vlp::Expected<vlp::LedMap> back = vlp::read_map_file(downloaded);
  ASSERT_TRUE(original.ok() && back.ok());
  EXPECT_EQ(back->leds.size(), original->leds.size());
  r = run({"map", "list"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::ContainsRegex("lab-a +1 +3 "));
  EXPECT_EQ(run({"stats"}).code, 0);

  // Space again: the next upload is version 2.
  std::filesystem::remove(disk.path() / "filler");
  r = run({"map", "upload", kData + "/lab-a.json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("version 2"));
}

}  // namespace
