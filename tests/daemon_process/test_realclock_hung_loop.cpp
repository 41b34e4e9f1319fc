// On the real clock: a simulated DAQ read that hangs for 3 s (io_hang), as a hung driver's
// does, freezes none of status, set, stop and abort: none of them waits on the servo thread.
// Label `realclock`: run alone (RUN_SERIAL), its margin (0.5 s against about 1 ms) measured on a
// loaded 2-core machine.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "daemon_process.hpp"

namespace shake::test::realclock_hung_loop_test {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(DaemonSafety, AHungServoLoopDoesNotFreezeStatusSetStopOrAbort) {
  // On the real clock, the simulated DAQ's next read blocks for 3 s (io_hang), as a hung driver
  // does. Every immediate command must still answer at once: none of them waits on the servo
  // thread (before, set/stop/abort posted to it and waited for it to take the command).
  std::string rig = rig_with(test_rig_text(), "faults: []",
                             "faults: [{time_s: 0.5, kind: io_hang, duration_s: 3}]");
  rig = rig_with(rig, "max_consecutive_misses: 250", "max_consecutive_misses: 10000");
  DaemonProcess::Launch launch;
  launch.virtual_time = false;
  DaemonProcess d(rig, launch);
  UnixClient c(d.socket());
  // Wait until the tick counter stands still: the loop is inside the hang.
  std::uint64_t last = 0;
  auto still_since = Clock::now();
  const auto give_up = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < give_up) {
    const auto tick = request(c, {{"cmd", "status"}})["tick"].get<std::uint64_t>();
    if (tick != last) {
      last = tick;
      still_since = Clock::now();
    } else if (seconds_since(still_since) > 0.3 && tick > 0) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(seconds_since(still_since), 0.3) << "the loop never hung: " << d.log();
  double slowest = 0;
  std::string slowest_cmd;
  for (const json& r : {json{{"cmd", "status"}},
                        json{{"cmd", "set"}, {"path", "servo.gains.x.kp"}, {"value", 12.0}},
                        json{{"cmd", "stop"}}, json{{"cmd", "abort"}}, json{{"cmd", "status"}}}) {
    const auto t0 = Clock::now();
    const json reply = request(c, r, std::chrono::milliseconds(10000));
    EXPECT_EQ(reply["ok"], true) << r.dump() << " -> " << reply.dump();
    if (seconds_since(t0) > slowest) {
      slowest = seconds_since(t0);
      slowest_cmd = r["cmd"];
    }
  }
  const auto tick = request(c, {{"cmd", "status"}})["tick"].get<std::uint64_t>();
  EXPECT_EQ(tick, last) << "still inside the hang when the commands were answered";
  std::printf("during a 3 s DAQ hang: slowest immediate reply %.1f ms (%s)\n", 1e3 * slowest,
              slowest_cmd.c_str());
  EXPECT_LT(slowest, 0.5) << slowest_cmd << " waited for the hung servo thread";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::realclock_hung_loop_test
