// The runner in virtual time: no hardening, no privilege, as fast as the CPU allows.
#include <sched.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>

#include "config/rig_config.hpp"
#include "daemon/rt/rt_runner.hpp"

namespace rt_runner_test {
namespace {

using namespace shake::daemon::rt;

struct SimTick {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<int> policy{-1};
  void operator()(const TickInfo& info) noexcept {
    if (info.tick == 0) policy.store(sched_getscheduler(0));
    ticks.fetch_add(1);
  }
};

TEST(RtRunner, VirtualTimeRunsTenSimulatedSecondsWithoutSleeping) {
  shake::config::RigConfig rig;  // defaults: 1 kHz, priority 80, require false
  RunnerOptions options = RunnerOptions::from_rig(rig, /*virtual_time=*/true);
  options.max_ticks = 10'000;
  SimTick tick;
  RtRunner<SimTick> runner(options, tick);
  const std::int64_t t0 = runner.clock().now_ns();
  const RtReport report = runner.start();
  ASSERT_TRUE(report.ok()) << report.refusal;
  EXPECT_TRUE(report.warnings.empty()) << "virtual time asks for no privilege";
  runner.wait();
  EXPECT_EQ(tick.ticks.load(), 10'000U);
  EXPECT_EQ(tick.policy.load(), SCHED_OTHER) << "a virtual-time loop must not hog a CPU at FIFO";
  EXPECT_EQ(runner.clock().now_ns() - t0, 10'000 * 1'000'000LL) << "exactly 10 s of sim time";
  const auto s = runner.status();
  EXPECT_EQ(s.ticks, 10'000U);
  EXPECT_EQ(s.wakeup.max_ns, 0);
  EXPECT_EQ(s.missed, 0U);
  EXPECT_EQ(runner.progress(), 10'000U);
  EXPECT_FALSE(runner.faulted());
}

TEST(RtRunner, StopEndsAnUnboundedRun) {
  RunnerOptions options = RunnerOptions::from_rig(shake::config::RigConfig{}, true);
  SimTick tick;
  RtRunner<SimTick> runner(options, tick);
  ASSERT_TRUE(runner.start().ok());
  while (runner.progress() < 1000) {
  }
  runner.stop();
  const std::uint64_t at_stop = tick.ticks.load();
  EXPECT_GE(at_stop, 1000U);
  EXPECT_EQ(runner.status().ticks, at_stop);
}

}  // namespace
}  // namespace rt_runner_test
