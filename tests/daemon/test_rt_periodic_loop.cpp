// The periodic loop: absolute grid, cyclictest-style skipping of late ticks, the miss fault,
// stopping, and a tick body (read -> law -> write -> record) that never touches the heap.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "config/rig_config.hpp"
#include "daemon/rt/clock.hpp"
#include "daemon/rt/periodic_loop.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "support/no_alloc_guard.hpp"

namespace rt_periodic_loop_test {
namespace {

using namespace shake::daemon::rt;

constexpr std::int64_t kPeriod = 1'000'000;  // 1 kHz
constexpr std::int64_t kStart = 5'000'000'000;

// Records what each tick saw; optionally burns virtual time on chosen ticks.
struct RecordingTick {
  VirtualClock* clock = nullptr;
  std::vector<TickInfo> seen;
  std::vector<std::int64_t> burn_ns;  // per executed tick, virtual compute time

  void operator()(const TickInfo& info) noexcept {
    seen.push_back(info);  // test bookkeeping, reserved up front
    if (info.tick < burn_ns.size()) clock->advance_ns(burn_ns[info.tick]);
  }
};

struct Fixture {
  VirtualClock clock{kStart};
  RecordingTick tick;
  std::unique_ptr<LatencyStats> stats = std::make_unique<LatencyStats>();
  std::unique_ptr<LoopEventRing> events = std::make_unique<LoopEventRing>();
  PeriodicLoop<RecordingTick> loop;

  explicit Fixture(std::uint64_t max_misses = 5)
      : loop(clock, LoopTiming{kPeriod, max_misses}, tick, *stats, events.get()) {
    tick.clock = &clock;
    tick.seen.reserve(10'000);
  }
};

TEST(PeriodicLoop, VirtualTimeRunsOnAnExactGridWithZeroLatency) {
  Fixture f;
  f.loop.run(1000);
  ASSERT_EQ(f.tick.seen.size(), 1000U);
  for (std::size_t k = 0; k < 1000; ++k) {
    const auto& t = f.tick.seen[k];
    EXPECT_EQ(t.tick, k);
    EXPECT_EQ(t.period_index, k);
    EXPECT_EQ(t.scheduled_ns, kStart + static_cast<std::int64_t>(k + 1) * kPeriod);
    EXPECT_EQ(t.wake_ns, t.scheduled_ns);
  }
  EXPECT_EQ(f.clock.now_ns(), kStart + 1000 * kPeriod) << "1000 ticks = exactly 1 s of sim time";
  const auto s = f.stats->snapshot();
  EXPECT_EQ(s.ticks, 1000U);
  EXPECT_EQ(s.wakeup.max_ns, 0);
  EXPECT_EQ(s.missed, 0U);
  EXPECT_EQ(f.loop.progress(), 1000U);
  EXPECT_FALSE(f.loop.faulted());
}

TEST(PeriodicLoop, ALateTickCountsItsMissesAndTheGridRealigns) {
  Fixture f;
  f.tick.burn_ns.assign(20, 0);
  f.tick.burn_ns[10] = 3 * kPeriod + kPeriod / 2;  // tick 10 ends 3.5 periods after its wake-up
  f.loop.run(20);

  // Tick 10 woke at k = 10 and ran until t_10 + 3.5 T: t_11, t_12, t_13 are in the past, so
  // they are skipped (3 misses) and the next tick is t_14, on the original grid.
  const auto& late = f.tick.seen[10];
  const auto& after = f.tick.seen[11];
  EXPECT_EQ(late.period_index, 10U);
  EXPECT_EQ(after.period_index, 14U);
  EXPECT_EQ(after.scheduled_ns, kStart + 15 * kPeriod);
  EXPECT_EQ(after.wake_ns, after.scheduled_ns);
  EXPECT_EQ((after.scheduled_ns - kStart) % kPeriod, 0) << "still on the grid";
  for (std::size_t i = 12; i < 20; ++i) {
    EXPECT_EQ(f.tick.seen[i].period_index, f.tick.seen[i - 1].period_index + 1);
  }

  const auto s = f.stats->snapshot();
  EXPECT_EQ(s.missed, 3U);
  EXPECT_EQ(s.max_consecutive_missed, 3U);
  EXPECT_EQ(s.consecutive_missed, 0U) << "the next tick was on time";
  EXPECT_EQ(s.compute.max_ns, 3 * kPeriod + kPeriod / 2);
  EXPECT_FALSE(f.loop.faulted()) << "3 < max_consecutive_misses = 5";

  Sequenced<LoopEvent> e;
  ASSERT_TRUE(f.events->pop(e));
  EXPECT_EQ(e.value.kind, LoopEventKind::DeadlineMissed);
  EXPECT_EQ(e.value.value, 3);
  EXPECT_FALSE(f.events->pop(e));
}

TEST(PeriodicLoop, ATickEndingExactlyOnTheNextDeadlineIsNotLate) {
  Fixture f;
  f.tick.burn_ns.assign(5, kPeriod);
  f.loop.run(5);
  EXPECT_EQ(f.stats->snapshot().missed, 0U);
  EXPECT_EQ(f.tick.seen[4].period_index, 4U);
}

TEST(PeriodicLoop, ConsecutiveMissesLatchTheFaultAndTheBodySeesIt) {
  Fixture f(5);
  f.tick.burn_ns.assign(30, 0);
  // Ticks 3, 4: two misses each (4 in a row); tick 5 one more -> 5 consecutive -> fault.
  f.tick.burn_ns[3] = 2 * kPeriod + 1;
  f.tick.burn_ns[4] = 2 * kPeriod + 1;
  f.tick.burn_ns[5] = kPeriod + 1;
  f.loop.run(10);
  EXPECT_TRUE(f.loop.faulted());
  EXPECT_FALSE(f.tick.seen[5].faulted);
  EXPECT_TRUE(f.tick.seen[6].faulted) << "the body learns of the fault on the next tick";
  EXPECT_EQ(f.stats->snapshot().max_consecutive_missed, 5U);

  std::vector<LoopEventKind> kinds;
  Sequenced<LoopEvent> e;
  while (f.events->pop(e)) kinds.push_back(e.value.kind);
  ASSERT_EQ(kinds.size(), 4U);
  EXPECT_EQ(kinds.back(), LoopEventKind::MissFault);

  f.loop.clear_fault();
  EXPECT_FALSE(f.loop.faulted());
}

TEST(PeriodicLoop, MissesBrokenByOnTimeTicksDoNotFault) {
  Fixture f(5);
  f.tick.burn_ns.assign(40, 0);
  for (std::size_t i = 0; i < 40; i += 2) f.tick.burn_ns[i] = 2 * kPeriod + 1;  // 2 misses
  f.loop.run(40);
  const auto s = f.stats->snapshot();
  EXPECT_EQ(s.missed, 40U);
  EXPECT_EQ(s.max_consecutive_missed, 2U);
  EXPECT_FALSE(f.loop.faulted());
}

TEST(PeriodicLoop, StopFromAnotherThreadEndsARealTimeRun) {
  RealClock clock;
  std::atomic<std::uint64_t> count{0};
  auto body = [&count](const TickInfo&) noexcept { count.fetch_add(1); };
  auto stats = std::make_unique<LatencyStats>();
  PeriodicLoop<decltype(body)> loop(clock, LoopTiming{kPeriod, 1000}, body, *stats);
  std::thread rt([&loop] { loop.run(); });
  while (count.load() < 20) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  loop.request_stop();
  rt.join();
  const auto s = stats->snapshot();
  EXPECT_GE(s.ticks, 20U);
  EXPECT_GE(s.wakeup.min_ns, 0) << "an absolute sleep never returns early";
  EXPECT_EQ(s.ticks, count.load());
}

TEST(PeriodicLoop, RealClockTicksAreScheduledOnTheAbsoluteGrid) {
  RealClock clock;
  std::vector<TickInfo> seen;
  seen.reserve(50);
  auto body = [&seen](const TickInfo& t) noexcept { seen.push_back(t); };
  auto stats = std::make_unique<LatencyStats>();
  PeriodicLoop<decltype(body)> loop(clock, LoopTiming{kPeriod, 1000}, body, *stats);
  loop.run(50);
  ASSERT_EQ(seen.size(), 50U);
  for (const auto& t : seen) {
    EXPECT_EQ(t.scheduled_ns - seen.front().scheduled_ns,
              static_cast<std::int64_t>(t.period_index - seen.front().period_index) * kPeriod);
    EXPECT_GE(t.wake_ns, t.scheduled_ns);
  }
}

TEST(PeriodicLoop, LoopTimingFollowsTheRigConfig) {
  shake::config::RigConfig rig;
  rig.fs_hz = 2000.0;
  rig.realtime.max_consecutive_misses = 7;
  const LoopTiming t = loop_timing(rig);
  EXPECT_EQ(t.period_ns, 500'000);
  EXPECT_EQ(t.max_consecutive_misses, 7U);
}

// A servo-shaped body: read the inputs, run a control law, write the outputs, push a record.
// Plant: 16 first-order actuators x' = (u - x) / tau, discretised exactly; law: u = kp (r - x).
struct ServoShapedTick {
  static constexpr int kN = 16;
  struct Record {
    std::uint64_t period_index;
    double x[kN];
    double u[kN];
  };
  double x[kN] = {};
  double u[kN] = {};
  double reference = 0.01;
  double kp = 4.0;
  double decay = 0.0;  // exp(-T / tau)
  SpscRing<Record, 1024>* ring = nullptr;

  void operator()(const TickInfo& info) noexcept {
    double measured[kN];
    for (int i = 0; i < kN; ++i) measured[i] = x[i];                          // read
    for (int i = 0; i < kN; ++i) u[i] = kp * (reference - measured[i]);       // control law
    for (int i = 0; i < kN; ++i) x[i] = decay * x[i] + (1.0 - decay) * u[i];  // write -> plant
    Record r{};
    r.period_index = info.period_index;
    for (int i = 0; i < kN; ++i) {
      r.x[i] = measured[i];
      r.u[i] = u[i];
    }
    ring->push(r);
  }
};

TEST(PeriodicLoop, ServoShapedTicksNeverAllocateAndConvergeToTheClosedForm) {
  VirtualClock clock;
  auto ring = std::make_unique<SpscRing<ServoShapedTick::Record, 1024>>();
  auto stats = std::make_unique<LatencyStats>();
  auto events = std::make_unique<LoopEventRing>();
  ServoShapedTick tick;
  tick.decay = std::exp(-1e-3 / 0.02);  // tau = 20 ms at 1 kHz
  tick.ring = ring.get();
  PeriodicLoop<ServoShapedTick> loop(clock, LoopTiming{kPeriod, 5}, tick, *stats, events.get());
  {
    shake::test::NoAllocGuard guard("1000 ticks of read -> law -> write -> record");
    loop.run(1000);
  }
  // Closed loop x_{k+1} = a x_k + (1 - a) kp (r - x_k) settles at x* = kp r / (1 + kp).
  const double x_star = tick.kp * tick.reference / (1.0 + tick.kp);
  for (double xi : tick.x) EXPECT_NEAR(xi, x_star, 1e-12);
  EXPECT_EQ(ring->size(), 1000U);
  EXPECT_EQ(ring->overruns(), 0U);
  Sequenced<ServoShapedTick::Record> first;
  ASSERT_TRUE(ring->pop(first));
  EXPECT_EQ(first.seq, 0U);
  EXPECT_DOUBLE_EQ(first.value.u[0], tick.kp * tick.reference) << "from rest: u = kp r";
}

}  // namespace
}  // namespace rt_periodic_loop_test
