// The simulated rig of docs/operator-guide.md as a new user starts it:
// `shaketabled --config config/sim.yaml`, no group created first, no --virtual-time. It starts
// with a socket only its owner may use and keeps time on an ordinary machine's clock (its
// deadline tolerance suits a desktop).
// Label `realclock`: run alone (RUN_SERIAL); 2 s of a loaded 2-core machine's clock.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <thread>

#include "daemon_process.hpp"

namespace shake::test::realclock_shipped_sim_rig_test {
namespace {

TEST(ShippedSimRig, StartsWithoutAGroupOnAnOwnerOnlySocketAndKeepsTimeOnTheRealClock) {
  DaemonProcess::Launch launch;
  launch.virtual_time = false;
  DaemonProcess d(read_file(fs::path(SHAKE_SOURCE_DIR) / "config" / "sim.yaml"), launch);
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  struct stat st {};
  ASSERT_EQ(lstat(d.socket().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u) << "no socket_group: the owner's socket only";
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const json s = request(c, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "idle") << s.dump() << "\n" << d.log();
  EXPECT_TRUE(s["fault"].is_null()) << s.dump();
  EXPECT_GT(s["tick"].get<std::uint64_t>(), 1000u) << "the servo loop ran on the real clock";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::realclock_shipped_sim_rig_test
