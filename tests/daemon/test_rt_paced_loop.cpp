// The periodic loop paced by hardware (rt::Pacer, `pacing: daq`): the board's period replaces
// the clock's sleep, its skipped scans are the missed periods, and a pacer that does not pace
// hands the period back to the clock.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "daemon/rt/clock.hpp"
#include "daemon/rt/pacer.hpp"
#include "daemon/rt/periodic_loop.hpp"

namespace rt_paced_loop_test {
namespace {

using namespace shake::daemon::rt;

constexpr std::int64_t kPeriod = 1'000'000;
constexpr std::int64_t kStart = 7'000'000'000;

/// A board whose scan clock runs at `board_period_ns` on the virtual clock: each wait blocks
/// until the next scan ends (virtual time jumps there), unless the script says the scan was
/// already there, or scans were skipped, or it does not pace.
struct ScriptedBoard final : Pacer {
  VirtualClock& clock;
  std::int64_t board_period_ns;
  std::int64_t next_scan_ns;
  std::vector<Pace> script;  // per wait; past its end: paced, waited, none skipped
  std::size_t waits = 0;

  ScriptedBoard(VirtualClock& c, std::int64_t period)
      : clock(c), board_period_ns(period), next_scan_ns(c.now_ns() + period) {}

  Pace wait_next_period() noexcept override {
    const Pace p = waits < script.size() ? script[waits] : Pace{true, true, 0};
    ++waits;
    if (!p.paced) return p;
    next_scan_ns += static_cast<std::int64_t>(p.skipped) * board_period_ns;
    if (p.waited) clock.sleep_until_ns(next_scan_ns);
    next_scan_ns += board_period_ns;
    return p;
  }
};

struct Recorder {
  VirtualClock* clock = nullptr;
  std::vector<TickInfo> seen;
  std::vector<std::int64_t> burn_ns;
  void operator()(const TickInfo& info) noexcept {
    seen.push_back(info);
    if (info.tick < burn_ns.size()) clock->advance_ns(burn_ns[info.tick]);
  }
};

struct Fixture {
  VirtualClock clock{kStart};
  Recorder tick;
  std::unique_ptr<LatencyStats> stats = std::make_unique<LatencyStats>();
  ScriptedBoard board;
  PeriodicLoop<Recorder> loop;

  explicit Fixture(std::int64_t board_period = kPeriod, std::uint64_t max_misses = 5)
      : board(clock, board_period),
        loop(clock, LoopTiming{kPeriod, max_misses}, tick, *stats, nullptr, &board) {
    tick.clock = &clock;
    tick.seen.reserve(10'000);
  }
};

TEST(PacedLoop, TheBoardsClockPacesTheLoopNotTheCpusAndItsDriftIsNoMiss) {
  // The board's crystal is 0.1 % slow: 5000 ticks take 5005 ms. On the CPU's grid that drift
  // would be 5 periods late by the end; on the board's grid no tick is late or missed.
  Fixture f(kPeriod + kPeriod / 1000);
  f.loop.run(5000);
  EXPECT_EQ(f.board.waits, 5000U);
  EXPECT_EQ(f.clock.now_ns(), kStart + 5000 * (kPeriod + kPeriod / 1000));
  const auto s = f.stats->snapshot();
  EXPECT_EQ(s.missed, 0U);
  EXPECT_EQ(s.wakeup.max_ns, 0);
  EXPECT_EQ(f.tick.seen.back().period_index, 4999U);
}

TEST(PacedLoop, SkippedScansAreMissedPeriodsAndEnoughInARowLatchTheFault) {
  Fixture f(kPeriod, /*max_misses=*/5);
  f.board.script.assign(30, Pace{true, true, 0});
  f.board.script[10].skipped = 2;  // two scans older than the one taken
  f.loop.run(20);
  EXPECT_EQ(f.stats->snapshot().missed, 2U);
  EXPECT_EQ(f.tick.seen[10].period_index, 12U) << "the grid index counts the skipped periods";
  EXPECT_EQ(f.tick.seen[11].period_index, 13U);
  EXPECT_FALSE(f.loop.faulted());

  Fixture g(kPeriod, 5);
  g.board.script.assign(30, Pace{true, true, 0});
  g.board.script[3].skipped = 5;
  g.loop.run(10);
  EXPECT_TRUE(g.loop.faulted()) << "5 missed periods in a row";
}

TEST(PacedLoop, AScanAlreadyWaitingMakesTheTickLateByWhatTheLastOneOverran) {
  Fixture f;
  f.tick.burn_ns.assign(10, 0);
  f.tick.burn_ns[4] = kPeriod + kPeriod / 4;  // tick 4 overruns its period by 0.25 T
  f.board.script.assign(10, Pace{true, true, 0});
  f.board.script[5] = Pace{true, false, 0};  // so the next scan was there when it asked
  f.loop.run(8);
  const auto& late = f.tick.seen[5];
  EXPECT_EQ(late.wake_ns - late.scheduled_ns, kPeriod / 4);
  EXPECT_EQ(late.scheduled_ns, f.tick.seen[4].scheduled_ns + kPeriod);
  EXPECT_EQ(f.stats->snapshot().wakeup.max_ns, kPeriod / 4);
}

TEST(PacedLoop, APeriodTheHardwareDoesNotPaceIsSleptOnTheClock) {
  Fixture f;
  f.board.script.assign(10, Pace{false, false, 0});  // e.g. the board is being reconfigured
  f.loop.run(10);
  EXPECT_EQ(f.board.waits, 10U);
  EXPECT_EQ(f.clock.now_ns(), kStart + 10 * kPeriod) << "the clock's own grid";
  EXPECT_EQ(f.stats->snapshot().missed, 0U);
}

}  // namespace
}  // namespace rt_paced_loop_test
