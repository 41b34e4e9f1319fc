// The open-loop valve offset (commissioning's `valve`) on the real ServoStation over the
// simulated rig, under the no-allocation guard: from the low stage with the servo off and
// from hold; every other valve at null in every tick; the offset ends before any trip; stop,
// abort, hydraulics off, a stale ticket and a trip each end it as they should; a stuck valve
// shows as no response.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "daemon/jobs/open_loop_verdict.hpp"
#include "earthquake_drive.hpp"
#include "station_rig.hpp"
#include "support/no_alloc_guard.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test::station_open_loop_test {
namespace {

using control::servo::ServoMode;
using daemon::OpenLoopRecord;
using Outcome = OpenLoopRecord::Outcome;

class OpenLoop : public ::testing::Test {
 protected:
  explicit OpenLoop(config::RigConfig rig = shipped_rig("sim.yaml")) : r_(std::move(rig)) {}

  /// `hydraulics low`: the low stage, the servo off.
  void pressurise_low() {
    const auto& h = r_.rig().hydraulics;
    r_.backend().set_supply_pressure_target(h.low_pressure_pa);
    r_.run(h.pressure_ramp_s + h.low_to_high_delay_s);
    ASSERT_EQ(r_.status().servo_mode, ServoMode::Off);
  }
  /// Asks for the offset with the ticket of now (or `ticket`); the station takes it next tick.
  void ask(const std::string& actuator, double offset, double seconds,
           std::optional<daemon::RunTicket> ticket = {}) {
    daemon::StationCommand c{daemon::StationCommandKind::OpenLoop};
    c.actuator = r_.rig().actuator_index(actuator);
    c.offset = offset;
    c.ticks = std::llround(seconds * r_.rig().fs_hz);
    c.ticket = ticket.value_or(r_.station().ticket());
    serial_ = r_.status().open_loop.serial + 1;
    ASSERT_TRUE(r_.station().post(c));
  }
  /// Ticks until the offset asked for has ended (at most `seconds`); checks every tick that no
  /// valve but `actuator`'s moved, as the sample records show.
  OpenLoopRecord finish(const std::string& actuator, double seconds = 3.0) {
    const int a = r_.rig().actuator_index(actuator);
    r_.run_until(seconds, [&] {
      drain_checking(a);
      const OpenLoopRecord rec = r_.status().open_loop;
      return rec.serial == serial_ && rec.outcome != Outcome::Pending;
    });
    return r_.status().open_loop;
  }
  void drain_checking(int actuator) {
    daemon::rt::Sequenced<daemon::SampleRecord> s;
    while (r_.station().samples().pop(s)) {
      if (s.value.servo_mode != static_cast<std::uint8_t>(ServoMode::OpenLoop)) continue;
      ++open_ticks_;
      for (int k = 0; k < r_.rig().actuator_count(); ++k) {
        if (k == actuator) continue;
        if (s.value.valve[static_cast<std::size_t>(k)] != 0.0f) others_moved_ = true;
      }
    }
  }

  StationRig r_;
  std::uint64_t serial_ = 0;
  bool others_moved_ = false;
  long open_ticks_ = 0;  ///< sample records of open-loop ticks seen
};

TEST_F(OpenLoop, AtTheLowStageEveryValveShowsItsPolarityAndNoOtherValveMoves) {
  pressurise_low();
  for (const auto& table : r_.rig().tables) {
    for (const auto& act : table.actuators) {
      for (const double offset : {0.02, -0.02}) {
        // `valve`'s doublet: the offset, then its reversal (the drift cancels).
        OpenLoopRecord forward, reverse;
        {
          NoAllocGuard guard("open-loop offset and its reversal");
          ask(act.name, offset, 0.25);
          forward = finish(act.name);
          ask(act.name, -offset, 0.25);
          reverse = finish(act.name);
        }
        ASSERT_EQ(forward.outcome, Outcome::Completed) << act.name << " " << offset;
        ASSERT_EQ(reverse.outcome, Outcome::Completed) << act.name << " " << offset;
        const auto v = daemon::judge_open_loop(forward, &reverse, r_.rig().fs_hz);
        EXPECT_EQ(v.polarity, "as commanded") << act.name << " " << offset;
        EXPECT_EQ(v.evidence, "load_pressure") << act.name << " " << offset;
        EXPECT_GE(std::abs(v.pressure_change_pa), 1e6) << act.name << " " << offset;
        EXPECT_EQ(r_.status().servo_mode, ServoMode::Off) << "back to the valves at null";
        EXPECT_EQ(r_.status().fault, daemon::FaultCode::None) << act.name << " " << offset;
      }
    }
  }
  EXPECT_FALSE(others_moved_) << "every other valve at null in every tick";
  EXPECT_GT(open_ticks_, 16 * 2 * 400) << "the records of the open-loop ticks were seen";
  EXPECT_LT(r_.worst_overtravel(), -0.05) << "millimetres, not the stroke";
}

TEST_F(OpenLoop, FromHoldTheOffsetFadesOutBeforeTheForceFightTripsThenTheServoHolds) {
  r_.hydraulics_on();
  const double limit = r_.rig().safety.force_fight_pa.limit;
  for (const char* name : {"T1_X1", "T1_Z3", "T2_Y2"}) {
    const int a = r_.rig().actuator_index(name);
    const double before = r_.elongation(a);
    OpenLoopRecord rec;
    {
      NoAllocGuard guard("open-loop offset from hold");
      ask(name, 0.05, 2.0);
      rec = finish(name);
    }
    {
      ASSERT_EQ(rec.outcome, Outcome::Completed) << name;
      EXPECT_NE(rec.ended, OpenLoopRecord::Ended::Time) << name << ": half way to a trip first";
      EXPECT_LT(rec.max_internal_pressure_pa, 0.9 * limit) << name;
      EXPECT_LT(rec.end_tick - rec.start_tick, 1000u) << name;
      EXPECT_EQ(daemon::judge_open_loop(rec, nullptr, r_.rig().fs_hz).polarity, "as commanded")
          << name;
      // The record is the actuator's own LVDT: the truth moved the same way.
      EXPECT_GT(r_.elongation(a) - before, 0.5e-3) << name;
    }
    EXPECT_EQ(r_.status().servo_mode, ServoMode::Hold);
    EXPECT_EQ(r_.status().fault, daemon::FaultCode::None) << name;
    r_.run(2.0);  // the hold relaxes the fight before the next
  }
  EXPECT_FALSE(others_moved_);
}

TEST_F(OpenLoop, AStopFadesItOutAnAbortRampsItAndHydraulicsOffCutsIt) {
  pressurise_low();
  ask("T1_Y1", 0.03, 2.0);
  r_.run(0.3);
  r_.station().request_stop();
  OpenLoopRecord rec = finish("T1_Y1", 0.1);
  EXPECT_EQ(rec.outcome, Outcome::Stopped);
  EXPECT_LE(rec.end_tick - rec.start_tick, 300u + 22u) << "one 20 ms fade after the stop";
  EXPECT_EQ(r_.status().servo_mode, ServoMode::Off);

  ask("T1_Y1", 0.03, 2.0);
  r_.run(0.3);
  r_.station().request_abort();
  rec = finish("T1_Y1", 0.1);
  EXPECT_EQ(rec.outcome, Outcome::Aborted);
  EXPECT_EQ(r_.status().servo_mode, ServoMode::Abort) << "the 50 ms ramp, as for any output";
  r_.run(0.2);
  EXPECT_EQ(r_.status().servo_mode, ServoMode::Off);
  EXPECT_EQ(r_.status().fault, daemon::FaultCode::None)
      << "the valve under test stays out of the stuck-valve tests through the abort's ramp";

  ask("T1_Y1", 0.03, 2.0);
  r_.run(0.3);
  r_.post(daemon::StationCommandKind::Disarm);
  rec = finish("T1_Y1", 0.1);
  EXPECT_EQ(rec.outcome, Outcome::Aborted);
  EXPECT_EQ(r_.status().servo_mode, ServoMode::Off) << "hydraulics off: null at once";
}

TEST_F(OpenLoop, FromHoldAnAbortRampsTheOffsetWithoutAStuckValveTrip) {
  r_.hydraulics_on();
  ask("T1_X1", 0.02, 2.0);
  r_.run(0.06);  // on the plateau, before the fight ends it (about 140 ms at 0.02)
  ASSERT_EQ(r_.status().servo_mode, ServoMode::OpenLoop);
  r_.station().request_abort();
  const OpenLoopRecord rec = finish("T1_X1", 0.1);
  EXPECT_EQ(rec.outcome, Outcome::Aborted);
  r_.run(0.5);
  EXPECT_EQ(r_.status().servo_mode, ServoMode::Off);
  EXPECT_EQ(r_.status().fault, daemon::FaultCode::None) << daemon::fault_name(r_.status().fault);
}

TEST_F(OpenLoop, TheLowStageIsJudgedByTheSafetyMonitorThoughTheServoIsOff) {
  // `hydraulics low` may last the whole commissioning: a valve that sticks open must trip on
  // stroke and flow then, as under servo control. The margins are kept only while judged.
  pressurise_low();
  r_.run(0.5);
  const auto& m = r_.status().margins;
  EXPECT_GT(m.peak[control::safety::Margins::Stroke], 0.0);
  EXPECT_GT(m.peak[control::safety::Margins::Flow], 0.0);
}

TEST_F(OpenLoop, AStopAcknowledgedBeforeTheStationTakesItRefusesItWithNothingMoved) {
  pressurise_low();
  const daemon::RunTicket before = r_.station().ticket();
  r_.station().request_stop();  // after the job took its ticket, before the station took it
  ask("T1_X1", 0.02, 0.5, before);
  const OpenLoopRecord rec = finish("T1_X1", 0.1);
  EXPECT_EQ(rec.outcome, Outcome::Stopped);
  EXPECT_EQ(rec.end_tick, rec.start_tick);
  EXPECT_EQ(r_.status().servo_mode, ServoMode::Off);
}

/// The shipped rig with one fault of the simulated plant at `t` (s after activation).
config::RigConfig with_fault(double t, config::FaultKind kind, const std::string& actuator = "") {
  config::RigConfig rig = shipped_rig("sim.yaml");
  rig.backend.sim.faults.push_back(fault_event(rig, t, kind, actuator));
  return rig;
}

class OpenLoopEstop : public OpenLoop {
 protected:
  // 0.3 s after the low stage's dwell, during the offset asked for then.
  OpenLoopEstop() : OpenLoop(with_fault(low_stage_s() + 0.3, config::FaultKind::EStop)) {}
  static double low_stage_s() {
    const auto& h = shipped_rig("sim.yaml").hydraulics;
    return h.pressure_ramp_s + h.low_to_high_delay_s;
  }
};

TEST_F(OpenLoopEstop, AnEstopDuringTheOffsetNullsEveryValveInItsTick) {
  pressurise_low();
  ask("T2_X1", 0.03, 1.0);
  r_.run_until(1.0, [&] { return r_.status().fault != daemon::FaultCode::None; });
  ASSERT_EQ(r_.status().fault, daemon::FaultCode::EStop);
  EXPECT_EQ(r_.status().fault_record.null_tick,
            static_cast<std::int64_t>(r_.status().fault_record.tick))
      << "valves at null in the tick of the trip";
  EXPECT_EQ(finish("T2_X1", 0.1).outcome, Outcome::Faulted);
}

class OpenLoopStuckValve : public OpenLoop {
 protected:
  OpenLoopStuckValve() : OpenLoop(with_fault(0.5, config::FaultKind::ValveStuck, "T1_X2")) {}
};

TEST_F(OpenLoopStuckValve, AStuckValveShowsAsNoResponse) {
  pressurise_low();  // the spool stuck at null, before any pressure
  ask("T1_X2", 0.03, 0.5);
  const OpenLoopRecord rec = finish("T1_X2");
  ASSERT_EQ(rec.outcome, Outcome::Completed);
  const auto v = daemon::judge_open_loop(rec, nullptr, r_.rig().fs_hz);
  EXPECT_EQ(v.polarity, "unclear");
  EXPECT_EQ(v.evidence, "none") << "moved " << v.displacement_change_m << " m, pushed "
                                << v.pressure_change_pa << " Pa";
}

}  // namespace
}  // namespace shake::test::station_open_loop_test
