// The checks a job makes before it plays (daemon/jobs/write_check.hpp), on this machine's file
// systems.
#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <filesystem>

#include "config/load.hpp"
#include "daemon/jobs/write_check.hpp"

namespace shake::daemon::write_check_test {
namespace {

namespace fs = std::filesystem;

TEST(WriteCheck, AFolderThatTakesFilesPassesAndLeavesNothing) {
  const fs::path dir = fs::path(::testing::TempDir()) / "write-check";
  fs::create_directories(dir);
  EXPECT_EQ(cannot_write_in(dir.string()), std::nullopt);
  EXPECT_TRUE(fs::is_empty(dir)) << "the probe file is removed";
  fs::remove_all(dir);
}

TEST(WriteCheck, WhatCannotTakeAFileIsNamedWithTheKernelsReason) {
  const auto not_a_dir = cannot_write_in("/dev/null");
  ASSERT_TRUE(not_a_dir.has_value());
  EXPECT_EQ(not_a_dir->rfind("/dev/null: cannot write there: Not a directory", 0), 0u)
      << *not_a_dir;
  const auto missing = cannot_write_in("/nonexistent-shaketable-folder");
  ASSERT_TRUE(missing.has_value());
  EXPECT_NE(missing->find("No such file or directory"), std::string::npos) << *missing;
}

TEST(WriteCheck, MoreThanTheFreeSpaceIsRefusedInMegabytes) {
  const std::string dir = ::testing::TempDir();
  struct statvfs st {};
  ASSERT_EQ(statvfs(dir.c_str(), &st), 0);
  const auto free_bytes = static_cast<std::uintmax_t>(st.f_bavail) * st.f_frsize;
  EXPECT_EQ(short_of_space(dir, 1), std::nullopt);
  const auto short_of = short_of_space(dir, free_bytes + (std::uintmax_t{1} << 40));
  ASSERT_TRUE(short_of.has_value());
  EXPECT_NE(short_of->find(" MB free, and the campaign's files may take "), std::string::npos)
      << *short_of;
}

TEST(WriteCheck, TheCampaignsNeedGrowsWithItsRunsAndTheIdentification) {
  const auto rig =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  const std::int64_t n = 60'000;  // a 60 s record at 1 kHz
  const auto one = campaign_bytes_needed(rig, n, 1, 1, false);
  // Drive and response in doubles; 16 actuators' four signals and the supply in floats.
  const auto per_sample = rig.channels.size() * 16 + (4 * 16 + 1) * 4;
  // D0, k1 and their learning runs (4 runs), the 10 s noise run, 1 MB.
  EXPECT_EQ(one, 4 * n * per_sample + 10'000 * per_sample + 1'000'000);
  EXPECT_EQ(campaign_bytes_needed(rig, n, 1, 2, false) - one, 4 * n * per_sample);
  EXPECT_EQ(campaign_bytes_needed(rig, n, 1, 1, true) - one, 120'000 * per_sample);
  auto thin = rig;
  thin.recording.actuator_every = 5;
  const auto thin_sample = rig.channels.size() * 16 + 52;
  EXPECT_EQ(campaign_bytes_needed(thin, n, 1, 1, false),
            4 * n * thin_sample + 10'000 * thin_sample + 1'000'000);
  thin.recording.actuator_signals = false;
  EXPECT_EQ(campaign_bytes_needed(thin, n, 1, 1, false),
            (4 * n + 10'000) * rig.channels.size() * 16 + 1'000'000);
}

}  // namespace
}  // namespace shake::daemon::write_check_test
