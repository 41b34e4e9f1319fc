// The watchdog is pinged while the servo loop's tick counter moves, and not once it stalls.
#include <gtest/gtest.h>

#include "daemon/core/watchdog_gate.hpp"

namespace shake::daemon::watchdog_gate_test {
namespace {

TEST(WatchdogGate, PingsWhileTheLoopAdvancesAndStopsWhenItStalls) {
  WatchdogGate gate(0.5, 100, 10.0);
  EXPECT_TRUE(gate.may_ping(200, 10.1, false));
  EXPECT_TRUE(gate.may_ping(300, 10.2, false));
  // Stalled at 300 ticks: still within 0.5 s of the last progress, then not.
  EXPECT_TRUE(gate.may_ping(300, 10.6, false));
  EXPECT_FALSE(gate.may_ping(300, 10.8, false));
  EXPECT_FALSE(gate.may_ping(300, 20.0, false));
  // The loop comes back: pings resume at once.
  EXPECT_TRUE(gate.may_ping(301, 20.1, false));
}

TEST(WatchdogGate, AnIdleVirtualTimeStationIsWaitingNotStuck) {
  WatchdogGate gate(0.5, 0, 0.0);
  EXPECT_TRUE(gate.may_ping(0, 100.0, true));
  // The same stall during a run (or on the real clock) stops the pings.
  EXPECT_FALSE(gate.may_ping(0, 100.0, false));
}

TEST(WatchdogGate, AStallRightAfterStartCountsFromStart) {
  WatchdogGate gate(1.0, 42, 5.0);
  EXPECT_TRUE(gate.may_ping(42, 5.9, false));
  EXPECT_FALSE(gate.may_ping(42, 6.1, false));
}

}  // namespace
}  // namespace shake::daemon::watchdog_gate_test
