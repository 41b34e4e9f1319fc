// The fault latch alone (daemon/station/safety_supervisor.hpp), without the station: the first
// fault is the record and its event, a later one only escalates to a stronger action, reset is
// refused while the cause is present, track() finds the ticks to null and to rest; and the
// monitor's warnings and trips on the simulated rig's readings, under the no-allocation guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "controller_rig.hpp"
#include "daemon/station/drive_hold_controller.hpp"
#include "daemon/station/play_run.hpp"
#include "daemon/station/safety_supervisor.hpp"
#include "support/no_alloc_guard.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test::safety_supervisor_test {
namespace {

using config::TripAction;
using control::safety::Trip;
using daemon::FaultCode;
using daemon::FaultRecord;
using daemon::SafetySupervisor;

Trip trip_of(FaultCode code, TripAction action, int actuator = -1) {
  Trip t;
  t.code = code;
  t.action = action;
  t.actuator = static_cast<std::int16_t>(actuator);
  return t;
}

/// The events waiting in the ring, popped.
int drain(SafetySupervisor& s, FaultRecord* last = nullptr) {
  int n = 0;
  daemon::rt::Sequenced<FaultRecord> e;
  while (s.events().pop(e)) {
    ++n;
    if (last != nullptr) *last = e.value;
  }
  return n;
}

TEST(SafetySupervisor, TheFirstFaultIsTheRecordAndOnlyAStrongerActionEscalatesIt) {
  SafetySupervisor s(shipped_rig("sim-bare.yaml"));
  EXPECT_FALSE(s.latched());
  EXPECT_EQ(s.fault(), FaultCode::None);
  EXPECT_EQ(s.fault_actuator(), -1);

  EXPECT_EQ(s.latch(trip_of(FaultCode::LimitVelocity, TripAction::Stop, 3), 10, 0.010),
            TripAction::Stop);
  EXPECT_TRUE(s.latched());
  EXPECT_EQ(s.fault(), FaultCode::LimitVelocity);
  EXPECT_EQ(s.fault_actuator(), 3);
  EXPECT_EQ(s.record().tick, 10u);
  EXPECT_EQ(s.record().time_s, 0.010);
  EXPECT_EQ(s.record().trip.action, TripAction::Stop);
  EXPECT_EQ(s.record().escalated_by, FaultCode::None);
  FaultRecord event;
  EXPECT_EQ(drain(s, &event), 1) << "one event: the latch";
  EXPECT_EQ(event.trip.code, FaultCode::LimitVelocity);
  EXPECT_EQ(event.escalates, FaultCode::None);

  EXPECT_FALSE(s.latch(trip_of(FaultCode::LimitPressure, TripAction::Stop), 11, 0.011))
      << "as strong as the latched one: nothing to do";
  EXPECT_EQ(s.record().escalated_by, FaultCode::None);

  EXPECT_EQ(s.latch(FaultCode::ControlInvalid, -1, 12, 0.012), TripAction::Abort);
  EXPECT_EQ(s.fault(), FaultCode::LimitVelocity) << "the record keeps the first cause";
  EXPECT_EQ(s.fault_actuator(), 3);
  EXPECT_EQ(s.record().tick, 10u);
  EXPECT_EQ(s.record().escalated_by, FaultCode::ControlInvalid);
  EXPECT_EQ(s.record().trip.action, TripAction::Abort);

  EXPECT_EQ(s.latch(trip_of(FaultCode::EStop, TripAction::HydraulicsOff), 13, 0.013),
            TripAction::HydraulicsOff);
  EXPECT_EQ(s.record().escalated_by, FaultCode::EStop);
  EXPECT_EQ(s.record().trip.action, TripAction::HydraulicsOff);
  EXPECT_FALSE(s.latch(FaultCode::Deadline, -1, 14, 0.014));
  EXPECT_EQ(s.record().escalated_by, FaultCode::EStop);
  // Each escalation is an event of its own (logged with its evidence), marked as one.
  std::vector<FaultRecord> escalations;
  daemon::rt::Sequenced<FaultRecord> e;
  while (s.events().pop(e)) escalations.push_back(e.value);
  ASSERT_EQ(escalations.size(), 2u) << "ControlInvalid and EStop escalated it";
  EXPECT_EQ(escalations[0].trip.code, FaultCode::ControlInvalid);
  EXPECT_EQ(escalations[0].escalates, FaultCode::LimitVelocity);
  EXPECT_EQ(escalations[1].trip.code, FaultCode::EStop);
  EXPECT_EQ(escalations[1].tick, 13u);
}

TEST(SafetySupervisor, AnIoFailureCutsTheHydraulicsTheBackendOnlyReportsIt) {
  SafetySupervisor s(shipped_rig("sim-bare.yaml"));
  EXPECT_EQ(s.latch(FaultCode::Io, -1, 5, 0.005), TripAction::HydraulicsOff);
  EXPECT_EQ(s.record().trip.action, TripAction::HydraulicsOff);
  SafetySupervisor t(shipped_rig("sim-bare.yaml"));
  EXPECT_EQ(t.latch(FaultCode::Deadline, -1, 5, 0.005), TripAction::Abort) << "the others abort";
}

TEST(SafetySupervisor, AResetIsRefusedWhileTheCauseIsPresent) {
  SafetySupervisor s(shipped_rig("sim-bare.yaml"));
  (void)s.latch(FaultCode::Io, -1, 5, 0.005);
  s.reset({.io_failed = true, .loop_faulted = false});
  EXPECT_EQ(s.fault(), FaultCode::Io) << "the I/O still fails";
  EXPECT_TRUE(s.cause_present({.io_failed = true, .loop_faulted = false}));
  s.reset({.io_failed = false, .loop_faulted = true});
  EXPECT_FALSE(s.latched()) << "the I/O works again (the loop's miss fault is not its cause)";
  EXPECT_EQ(s.record().tick, 0u);
  EXPECT_EQ(s.fault_actuator(), -1);

  (void)s.latch(FaultCode::Deadline, -1, 6, 0.006);
  s.reset({.io_failed = false, .loop_faulted = true});
  EXPECT_EQ(s.fault(), FaultCode::Deadline);
  s.reset({});
  EXPECT_FALSE(s.latched());

  (void)s.latch(FaultCode::ControlInvalid, 2, 7, 0.007);
  EXPECT_EQ(s.fault_actuator(), 2);
  EXPECT_EQ(s.record().trip.candidates, 1u << 2);
  EXPECT_FALSE(s.cause_present({.io_failed = true, .loop_faulted = true}))
      << "gone with the valves at null";
  s.reset({.io_failed = true, .loop_faulted = true});
  EXPECT_FALSE(s.latched());
  s.reset({});  // nothing latched: nothing happens
  EXPECT_FALSE(s.latched());
}

TEST(SafetySupervisor, TrackFindsTheFirstTickAtNullAndFollowsTheCause) {
  SafetySupervisor s(shipped_rig("sim-bare.yaml"));
  std::array<double, 4> valve{0.1, 0.0, -0.2, 0.0};
  s.track(valve, 1, {});  // nothing latched: nothing tracked
  EXPECT_EQ(s.record().null_tick, -1);
  (void)s.latch(FaultCode::Io, -1, 5, 0.005);
  s.track(valve, 5, {.io_failed = true, .loop_faulted = false});
  EXPECT_EQ(s.record().null_tick, -1) << "two valves open";
  EXPECT_TRUE(s.record().cause_present);
  valve[0] = 0.0;
  s.track(valve, 6, {.io_failed = true, .loop_faulted = false});
  EXPECT_EQ(s.record().null_tick, -1) << "one valve open";
  valve[2] = 0.0;
  s.track(valve, 7, {});
  EXPECT_EQ(s.record().null_tick, 7);
  EXPECT_FALSE(s.record().cause_present);
  s.track(valve, 8, {});
  EXPECT_EQ(s.record().null_tick, 7) << "the first tick at null";
}

/// The readings the station hands the monitor, from the rig's frame.
control::safety::Readings readings_of(const ControllerRig& r,
                                      const std::array<double, hal::kMaxActuators>& applied,
                                      const hal::SensorFrame& sensors) {
  const auto n = static_cast<std::size_t>(r.rig().actuator_count());
  control::safety::Readings out;
  out.displacement_m = std::span<const double>(sensors.displacement_m.data(), n);
  out.pressure_pa = std::span<const double>(sensors.pressure_pa.data(), n);
  out.acceleration_g = std::span<const double>(sensors.acceleration_g.data(), n);
  out.valve = std::span<const double>(applied.data(), n);
  out.supply_pa = sensors.supply_pressure_pa;
  out.supply_target_pa = r.rig().hydraulics.supply_pressure_pa;
  out.estop_active = sensors.estop_active;
  out.supply_ok = sensors.supply_ok;
  return out;
}

TEST(SafetySupervisorOnRig, TheMonitorsWarningsAndATripLatchAndAreFollowedToRestWithoutAllocating) {
  auto cfg = shipped_rig("sim-bare.yaml");
  cfg.safety.dof_velocity_mps.limit = {0.05, 0.05, 0.05};  // warns on the drive below
  cfg.safety.dof_velocity_mps.action = TripAction::Indicate;
  ControllerRig r(cfg);
  SafetySupervisor& s = r.safety();
  daemon::DriveHoldController drive(r.rig(), r.law(), s);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4000, static_cast<Eigen::Index>(cfg.channels.size()));
  for (Eigen::Index i = 0; i < d.rows(); ++i)
    d(i, 1) = 0.01 * std::sin(2 * std::numbers::pi * 2.0 * static_cast<double>(i) / 1000.0);
  daemon::PlayRun run(1, daemon::RunKind::Play, d, r.rig());
  std::array<double, hal::kMaxActuators> applied{};
  const std::size_t bad = 5;
  std::int64_t trip_tick = -1;
  int events = 0;
  long actions = 0;
  // The station's order: the controller, the monitor, the write, track; a NaN LVDT reading in
  // one tick's readings once the run has played for a second.
  const auto tick = [&](bool nan) {
    const std::uint64_t t = r.ticks();
    r.compute(drive);
    hal::SensorFrame sensors = r.sensors();
    if (nan) sensors.displacement_m[bad] = std::numeric_limits<double>::quiet_NaN();
    if (const auto action = s.check(readings_of(r, applied, sensors), r.law(), t, 0.0)) {
      ++actions;
      if (trip_tick < 0) trip_tick = static_cast<std::int64_t>(t);
      drive.trip(*action);
      const auto v = r.valve();
      std::fill(v.begin(), v.end(), 0.0);  // the station's null in the tick of the trip
    }
    r.write();
    const auto v = r.valve();
    std::copy(v.begin(), v.end(), applied.begin());
    r.track();  // s.track(valve, t, no station causes)
    r.record(drive);
    events += drain(s);
  };
  {
    NoAllocGuard guard("the supervisor's ticks: held, warnings, a trip, to rest");
    r.backend().set_supply_pressure_target(cfg.hydraulics.supply_pressure_pa);
    for (int i = 0; i < 1500; ++i) tick(false);
    drive.arm();
    for (int i = 0; i < 500; ++i) tick(false);
    EXPECT_FALSE(s.latched()) << "holding trips nothing";
    EXPECT_TRUE(drive.start(run));
    for (int i = 0; i < 2000; ++i) tick(false);
    EXPECT_GT(s.warnings(), 0u) << "the drive crossed the indicate-level velocity";
    EXPECT_FALSE(s.latched()) << "a warning latches nothing";
    tick(true);
    for (int i = 0; i < 1500; ++i) tick(false);
  }
  EXPECT_EQ(s.last_warning().trip.code, FaultCode::LimitVelocity);
  EXPECT_EQ(s.fault(), FaultCode::SensorInvalid);
  EXPECT_EQ(s.fault_actuator(), static_cast<int>(bad));
  EXPECT_EQ(s.record().trip.action, TripAction::Abort);
  EXPECT_EQ(static_cast<std::int64_t>(s.record().tick), trip_tick);
  EXPECT_EQ(actions, 1) << "one action: the trip's, nothing stronger came after it";
  EXPECT_EQ(run.outcome.load(), daemon::RunOutcome::Faulted);
  EXPECT_EQ(s.record().null_tick, trip_tick) << "null in the tick of the trip";
  EXPECT_GE(s.record().rest_tick, trip_tick) << "the table came to rest";
  EXPECT_FALSE(s.record().cause_present) << "one bad reading: gone";
  EXPECT_EQ(static_cast<std::uint64_t>(events), s.warnings() + 1) << "each warning and the trip";
  s.reset({});
  EXPECT_FALSE(s.latched());
}

/// Holds the rig 1.5 s, arms it for 0.5 s and plays a sine of `amplitude_m` at `hz` on the
/// first channel through the supervisor, in the station's order (the controller, the monitor,
/// the trip's null, the write, track); `lie(sensors)` alters the readings for `lying` ticks
/// from play tick `from`, then the play goes on for `after` ticks.
template <class Lie>
void play_with_a_lying_sensor(ControllerRig& r, double amplitude_m, double hz, int from, int lying,
                              int after, Lie lie) {
  const auto& cfg = r.rig();
  SafetySupervisor& s = r.safety();
  daemon::DriveHoldController drive(cfg, r.law(), s);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4000, static_cast<Eigen::Index>(cfg.channels.size()));
  for (Eigen::Index i = 0; i < d.rows(); ++i)
    d(i, 0) = amplitude_m * std::sin(2 * std::numbers::pi * hz * static_cast<double>(i) / 1000.0);
  daemon::PlayRun run(1, daemon::RunKind::Play, d, cfg);
  std::array<double, hal::kMaxActuators> applied{};
  const auto tick = [&](bool lies) {
    const std::uint64_t t = r.ticks();
    r.compute(drive);
    hal::SensorFrame sensors = r.sensors();
    if (lies) lie(sensors);
    if (const auto action = s.check(readings_of(r, applied, sensors), r.law(), t, 0.0)) {
      drive.trip(*action);
      const auto v = r.valve();
      std::fill(v.begin(), v.end(), 0.0);
    }
    r.write();
    const auto v = r.valve();
    std::copy(v.begin(), v.end(), applied.begin());
    r.track();
    r.record(drive);
    drain(s);
  };
  r.backend().set_supply_pressure_target(cfg.hydraulics.supply_pressure_pa);
  for (int i = 0; i < 1500; ++i) tick(false);
  drive.arm();
  for (int i = 0; i < 500; ++i) tick(false);
  ASSERT_TRUE(drive.start(run));
  for (int i = 0; i < from; ++i) tick(false);
  for (int i = 0; i < lying; ++i) tick(true);
  for (int i = 0; i < after; ++i) tick(false);
}

// The trial's case: an LVDT at full scale trips as a sensor fault; when its reading comes back
// (a jump of the full stroke in a tick: a flow no null valve gives), its valve is not blamed
// for it: no escalation to valve_stuck and the supply stays for the operator to decide.
TEST(SafetySupervisorOnRig, AnLvdtBackFromFullScaleImplicatesNoValve) {
  const auto cfg = shipped_rig("sim-bare.yaml");
  ControllerRig r(cfg);
  const std::size_t bad = 4;  // T1_X1
  // 0.5 s at full scale (the trial's fault), then 2 s more.
  play_with_a_lying_sensor(r, 0.02, 1.0, 700, 500, 2000, [&](hal::SensorFrame& f) {
    f.displacement_m[bad] = cfg.sensors.displacement.range;
  });
  SafetySupervisor& s = r.safety();
  EXPECT_EQ(s.fault(), FaultCode::SensorSaturated);
  EXPECT_EQ(s.fault_actuator(), static_cast<int>(bad));
  EXPECT_EQ(s.record().escalated_by, FaultCode::None)
      << "escalated by " << daemon::fault_name(s.record().escalated_by);
  EXPECT_EQ(s.record().trip.action, TripAction::Abort);
  s.reset({});
  EXPECT_FALSE(s.latched());
}

// The trial's other case: a pressure transducer reading zero latched valve_stuck in 3 of 4
// runs (the flow model takes the zero as the load pressure). The sensor must be named: at four
// moments of the run, the latched fault is a sensor fault of that actuator.
TEST(SafetySupervisorOnRig, APressureTransducerAtZeroIsNamedNotItsValve) {
  const auto cfg = shipped_rig("sim.yaml");
  const std::size_t bad = 4;  // T1_X1
  for (const int at : {650, 700, 777, 910}) {
    ControllerRig r(cfg);
    play_with_a_lying_sensor(r, 0.03, 1.5, at, 1500, 0,
                             [&](hal::SensorFrame& f) { f.pressure_pa[bad] = 0.0; });
    const SafetySupervisor& s = r.safety();
    EXPECT_TRUE(control::safety::is_sensor_fault(s.fault()))
        << "zero from tick " << at << ": " << daemon::fault_name(s.fault()) << " at actuator "
        << s.fault_actuator();
    EXPECT_EQ(s.fault_actuator(), static_cast<int>(bad)) << "zero from tick " << at;
    EXPECT_EQ(s.record().escalated_by, FaultCode::None)
        << "zero from tick " << at << ": escalated by "
        << daemon::fault_name(s.record().escalated_by);
  }
}

}  // namespace
}  // namespace shake::test::safety_supervisor_test
