// The open-loop valve-test controller alone (daemon/station/open_loop_controller.hpp), over
// the simulated rig without the station: exactly the offset on the one valve (between its
// fades) and exactly null on every other, in every tick; back to off or to hold where the
// table is; a stop, an abort, a disarm and a trip each end it as they should; the refusals;
// and every path of its tick under the no-allocation guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "controller_rig.hpp"
#include "daemon/station/drive_hold_controller.hpp"
#include "daemon/station/open_loop_controller.hpp"
#include "support/no_alloc_guard.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test::open_loop_controller_test {
namespace {

using config::TripAction;
using control::servo::ServoController;
using control::servo::ServoMode;
using daemon::DriveHoldController;
using daemon::FaultCode;
using daemon::OpenLoopController;
using daemon::OpenLoopRecord;
using Outcome = OpenLoopRecord::Outcome;

class OpenLoopAlone : public ::testing::Test {
 protected:
  OpenLoopAlone()
      : r_(shipped_rig("sim.yaml")),
        drive_(r_.rig(), r_.law(), r_.safety()),
        open_(r_.rig(), r_.law(), r_.safety()) {}

  /// `hydraulics low`: the low stage, the law off.
  void pressurise_low() {
    const auto& h = r_.rig().hydraulics;
    r_.backend().set_supply_pressure_target(h.low_pressure_pa);
    run(h.pressure_ramp_s + 0.5);
    ASSERT_EQ(r_.law().mode(), ServoMode::Off);
  }
  /// `hydraulics on` (RigSession's sequence): the low stage, its dwell, armed by the
  /// drive/hold controller, the high stage.
  void pressurise_and_hold() {
    const auto& h = r_.rig().hydraulics;
    r_.backend().set_supply_pressure_target(h.low_pressure_pa);
    run(h.pressure_ramp_s + h.low_to_high_delay_s);
    drive_.arm();
    r_.backend().set_supply_pressure_target(h.supply_pressure_pa);
    run(1.5 * h.pressure_ramp_s);
    ASSERT_EQ(r_.law().mode(), ServoMode::Hold);
  }
  void run(double seconds) {
    const auto n = std::lround(seconds * r_.rig().fs_hz);
    for (long i = 0; i < n; ++i) r_.step(drive_, open_);
  }
  daemon::StationCommand offset(const std::string& actuator, double u, std::int64_t ticks) {
    daemon::StationCommand c{daemon::StationCommandKind::OpenLoop};
    c.actuator = r_.rig().actuator_index(actuator);
    c.offset = u;
    c.ticks = ticks;
    return c;
  }
  /// Whole ticks (the station's switch) until the offset has ended, at most `limit`; how many.
  long finish(long limit = 5000) {
    long n = 0;
    for (; n < limit && open_.in_progress(); ++n) r_.step(drive_, open_);
    return n;
  }
  [[nodiscard]] bool valves_null() {
    const auto v = r_.valve();
    return std::all_of(v.begin(), v.end(), [](double u) { return u == 0.0; });
  }
  [[nodiscard]] long fade_ticks() const {
    return std::lround(ServoController::kOpenLoopRampS * r_.rig().fs_hz);
  }

  ControllerRig r_;
  DriveHoldController drive_;
  OpenLoopController open_;
};

TEST_F(OpenLoopAlone, FromOffOneValveGetsExactlyTheOffsetAndEveryOtherExactlyNull) {
  pressurise_low();
  constexpr double kOffset = 0.02;
  constexpr std::int64_t kTicks = 250;
  const auto c = offset("T1_Y2", kOffset, kTicks);
  const auto a = static_cast<std::size_t>(c.actuator);
  const std::uint64_t start = r_.ticks();
  open_.start(c, start);
  ASSERT_EQ(r_.law().mode(), ServoMode::OpenLoop);
  ASSERT_TRUE(open_.in_progress());
  EXPECT_EQ(open_.last().outcome, Outcome::Pending);
  EXPECT_EQ(open_.last().serial, 1u);
  long plateau = 0, others_moved = 0;
  for (std::int64_t i = 0; i < kTicks; ++i) {
    r_.step(drive_, open_);
    const double u = r_.valve()[a];
    for (std::size_t k = 0; k < r_.valve().size(); ++k)
      if (k != a && r_.valve()[k] != 0.0) ++others_moved;
    if (i >= fade_ticks() - 1 && i < kTicks - fade_ticks() + 1) {
      EXPECT_EQ(u, kOffset) << "tick " << i << ": the plateau is the offset, exactly";
      ++plateau;
    } else if (i == kTicks - 1) {
      // The law is off at the end of this tick: the station writes null, as after any tick
      // that leaves the law off.
      EXPECT_EQ(u, 0.0) << "tick " << i;
    } else {
      EXPECT_GT(u, 0.0) << "tick " << i << ": no tick of the offset wasted at null";
      EXPECT_LT(u, kOffset) << "tick " << i << ": fading";
    }
  }
  EXPECT_EQ(others_moved, 0) << "every other valve at null in every tick";
  EXPECT_EQ(plateau, kTicks - 2 * (fade_ticks() - 1));
  EXPECT_FALSE(open_.in_progress());
  EXPECT_EQ(r_.law().mode(), ServoMode::Off) << "back to the mode it came from";
  const OpenLoopRecord rec = open_.last();
  EXPECT_EQ(rec.outcome, Outcome::Completed);
  EXPECT_EQ(rec.ended, OpenLoopRecord::Ended::Time);
  EXPECT_EQ(rec.actuator, c.actuator);
  EXPECT_EQ(rec.start_tick, start);
  EXPECT_EQ(rec.end_tick, start + kTicks - 1) << "the last open-loop tick";
  std::printf("T1_Y2 +%.2f: %.3f -> %.3f mm, %.2f -> %.2f MPa, fight %.2f MPa\n", kOffset,
              rec.displacement_start_m * 1e3, rec.displacement_end_m * 1e3,
              rec.pressure_start_pa * 1e-6, rec.pressure_end_pa * 1e-6,
              rec.max_internal_pressure_pa * 1e-6);
  EXPECT_GT(rec.pressure_end_pa - rec.pressure_start_pa, 1e6)
      << "the actuator answered its valve: its load pressure rose (the redundant one holds)";
  r_.step(drive_, open_);
  EXPECT_TRUE(valves_null()) << "off";
}

TEST_F(OpenLoopAlone, FromHoldItEndsBeforeTheFightTripsAndTheLawHoldsWhereTheTableIs) {
  pressurise_and_hold();
  const auto c = offset("T1_X1", 0.05, 2000);
  open_.start(c, r_.ticks());
  ASSERT_EQ(r_.law().mode(), ServoMode::OpenLoop);
  long others_moved = 0;
  long n = 0;
  for (; n < 3000 && open_.in_progress(); ++n) {
    r_.step(drive_, open_);
    if (r_.law().mode() != ServoMode::OpenLoop) break;  // held again: the drive/hold's output
    for (std::size_t k = 0; k < r_.valve().size(); ++k)
      if (static_cast<int>(k) != c.actuator && r_.valve()[k] != 0.0) ++others_moved;
  }
  EXPECT_EQ(others_moved, 0);
  EXPECT_FALSE(open_.in_progress());
  EXPECT_LT(n, 2000) << "ended before its time";
  const OpenLoopRecord rec = open_.last();
  EXPECT_EQ(rec.outcome, Outcome::Completed);
  EXPECT_NE(rec.ended, OpenLoopRecord::Ended::Time) << "half way to a trip first";
  EXPECT_LT(rec.max_internal_pressure_pa, 0.9 * r_.rig().safety.force_fight_pa.limit);
  ASSERT_EQ(r_.law().mode(), ServoMode::Hold) << "the drive/hold controller holds again";
  for (int t = 0; t < r_.law().tables(); ++t) {
    const auto ti = static_cast<std::size_t>(t);
    EXPECT_EQ(r_.law().state().hold[ti], r_.law().telemetry(t).q)
        << "table " << t << ": held at the pose measured when the offset ended";
  }
  EXPECT_FALSE(r_.safety().latched());
}

TEST_F(OpenLoopAlone, AStopFadesTheOffsetOutOverOneFadeAndItEndsStopped) {
  pressurise_low();
  const auto c = offset("T2_Z1", -0.02, 1000);
  const auto a = static_cast<std::size_t>(c.actuator);
  open_.start(c, r_.ticks());
  run(0.1);
  ASSERT_EQ(r_.valve()[a], -0.02);
  open_.stop();
  double last = 0.02;
  long n = 0;
  for (; n < 100 && r_.law().mode() == ServoMode::OpenLoop; ++n) {
    r_.step(drive_, open_);
    EXPECT_LE(std::abs(r_.valve()[a]), last) << "tick " << n << " of the fade-out";
    last = std::abs(r_.valve()[a]);
  }
  EXPECT_EQ(n, fade_ticks()) << "one fade, from the plateau";
  EXPECT_FALSE(open_.in_progress());
  EXPECT_EQ(open_.last().outcome, Outcome::Stopped);
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
}

TEST_F(OpenLoopAlone, AnAbortRampsTheOffsetToNullUnderTheDriveHoldController) {
  pressurise_low();
  const auto c = offset("T1_X2", 0.03, 1000);
  const auto a = static_cast<std::size_t>(c.actuator);
  open_.start(c, r_.ticks());
  run(0.1);
  ASSERT_EQ(r_.valve()[a], 0.03);
  open_.abort();
  EXPECT_EQ(r_.law().mode(), ServoMode::Abort) << "the drive/hold controller's abort ramp";
  r_.step(drive_, open_);
  EXPECT_EQ(r_.valve()[a], 0.03) << "bumpless: the ramp starts from the offset";
  EXPECT_FALSE(open_.in_progress());
  EXPECT_EQ(open_.last().outcome, Outcome::Aborted);
  run(ServoController::kAbortRampS);
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  r_.step(drive_, open_);
  EXPECT_TRUE(valves_null());
}

TEST_F(OpenLoopAlone, ADisarmOrATripNullsEveryValveInThatTickAndEndsTheOffset) {
  pressurise_low();
  auto c = offset("T1_Z1", 0.02, 1000);
  open_.start(c, r_.ticks());
  run(0.05);
  open_.disarm();
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  r_.step(drive_, open_);
  EXPECT_TRUE(valves_null());
  EXPECT_EQ(open_.last().outcome, Outcome::Aborted) << "Disarm (hydraulics off)";

  open_.start(c, r_.ticks());
  run(0.05);
  ASSERT_EQ(r_.safety().latch(FaultCode::Deadline, -1, r_.ticks(), 0.0), TripAction::Abort);
  open_.trip(TripAction::Abort);
  r_.step(drive_, open_);
  EXPECT_TRUE(valves_null());
  EXPECT_EQ(open_.last().outcome, Outcome::Faulted);
  EXPECT_EQ(open_.last().serial, 2u);

  open_.start(c, r_.ticks());  // latched: refused, nothing moves
  EXPECT_EQ(open_.last().outcome, Outcome::Refused);
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  EXPECT_FALSE(open_.in_progress());
  r_.safety().reset({});
  open_.refuse(c, r_.ticks(), Outcome::Stopped);  // the station's own refusal: a stale ticket
  EXPECT_EQ(open_.last().outcome, Outcome::Stopped);
  EXPECT_EQ(open_.last().serial, 4u) << "every offset asked for is counted";
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  c.actuator = r_.rig().actuator_count();  // not the rig's
  open_.start(c, r_.ticks());
  EXPECT_EQ(open_.last().outcome, Outcome::Refused);
}

TEST_F(OpenLoopAlone, AStopTripFadesTheOffsetOutAndItEndsFaulted) {
  pressurise_low();
  const auto c = offset("T2_X1", 0.02, 1000);
  open_.start(c, r_.ticks());
  run(0.1);
  control::safety::Trip stop;
  stop.code = FaultCode::LimitPressure;
  stop.action = TripAction::Stop;
  ASSERT_EQ(r_.safety().latch(stop, r_.ticks(), 0.0), TripAction::Stop);
  open_.trip(TripAction::Stop);
  EXPECT_EQ(r_.law().mode(), ServoMode::OpenLoop) << "fading out";
  EXPECT_EQ(finish(), fade_ticks());
  EXPECT_EQ(open_.last().outcome, Outcome::Faulted);
}

TEST(OpenLoopNoAlloc, EveryPathOfItsTickAllocatesNothing) {
  ControllerRig r(shipped_rig("sim.yaml"));
  DriveHoldController drive(r.rig(), r.law(), r.safety());
  OpenLoopController open(r.rig(), r.law(), r.safety());
  const auto& rig = r.rig();
  long ticks = 0;
  const auto run = [&](double seconds) {
    const auto n = std::lround(seconds * rig.fs_hz);
    for (long i = 0; i < n; ++i, ++ticks) r.step(drive, open);
  };
  daemon::StationCommand c{daemon::StationCommandKind::OpenLoop};
  c.actuator = rig.actuator_index("T1_Y1");
  c.offset = 0.02;
  c.ticks = 300;
  std::uint64_t completed = 0;
  {
    NoAllocGuard guard("the open-loop controller's ticks: from off, from hold, every end");
    r.backend().set_supply_pressure_target(rig.hydraulics.low_pressure_pa);
    run(1.5);
    open.start(c, r.ticks());  // from off, to its end
    run(0.35);
    if (open.last().outcome == Outcome::Completed) ++completed;
    open.start(c, r.ticks());
    run(0.1);
    open.stop();
    run(0.05);
    open.start(c, r.ticks());
    run(0.1);
    open.abort();
    run(0.1);
    open.start(c, r.ticks());
    run(0.1);
    open.disarm();
    run(0.01);
    r.backend().set_supply_pressure_target(rig.hydraulics.supply_pressure_pa);
    run(1.0);
    drive.arm();
    run(0.3);
    open.start(c, r.ticks());  // from hold
    run(0.35);
    if (open.last().outcome == Outcome::Completed) ++completed;
    open.start(c, r.ticks());
    run(0.1);
    EXPECT_EQ(r.safety().latch(FaultCode::Deadline, -1, r.ticks(), 0.0), TripAction::Abort);
    open.trip(TripAction::Abort);
    run(0.01);
    open.start(c, r.ticks());  // refused
  }
  EXPECT_GT(ticks, 3000);
  EXPECT_EQ(completed, 2u);
  EXPECT_EQ(open.last().outcome, Outcome::Refused);
  EXPECT_EQ(open.last().serial, 7u);
}

}  // namespace
}  // namespace shake::test::open_loop_controller_test
