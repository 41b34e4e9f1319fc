// What the station does with a trip: each action of a limit (indicate, stop, abort, hydraulics
// off), escalation, the fault record, the measured supply stage, and reset refused while the
// cause is present. The real ServoStation on the simulated rig (station_rig.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "safety_support.hpp"
#include "station_rig.hpp"

namespace shake::test::safety_actions_test {
namespace {

using config::TripAction;
using control::servo::ServoMode;
using daemon::FaultCode;
using daemon::RunOutcome;

/// X1 (table 1) 10 mm at 2 Hz for `seconds`: 0.126 m/s peak, quiet ends.
Eigen::MatrixXd sine_x1(double fs, double seconds) {
  const auto n = static_cast<Eigen::Index>(seconds * fs);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    d(i, 0) = 0.01 * std::pow(std::sin(std::numbers::pi * t / seconds), 2) *
              std::sin(2 * std::numbers::pi * 2.0 * t);
  }
  return d;
}

/// The shipped loaded rig with a DOF velocity limit of 0.05 m/s (the sine above crosses it).
config::RigConfig rig_with_velocity_limit(TripAction action) {
  auto rig = shipped_rig();
  rig.safety.dof_velocity_mps.limit = {0.05, 0.05, 0.05};
  rig.safety.dof_velocity_mps.action = action;
  return rig;
}

TEST(SafetyActions, IndicateWarnsOncePerCrossingAndTheRunGoesOn) {
  const auto cfg = rig_with_velocity_limit(TripAction::Indicate);
  StationRig rig(cfg);
  rig.hydraulics_on();
  daemon::PlayRun run(1, daemon::RunKind::Play, sine_x1(cfg.fs_hz, 4.0), cfg);
  EXPECT_EQ(rig.play(run), RunOutcome::Completed);
  const auto s = rig.status();
  EXPECT_EQ(s.fault, FaultCode::None);
  EXPECT_EQ(s.last_warning.trip.code, FaultCode::LimitVelocity) << describe(cfg, s.last_warning);
  EXPECT_EQ(s.last_warning.trip.table, 0);
  EXPECT_EQ(s.last_warning.trip.dof, 0);
  EXPECT_EQ(s.last_warning.trip.action, TripAction::Indicate);
  EXPECT_GE(std::abs(s.last_warning.trip.value), 0.05);
  // One warning per crossing, not per tick: the sine has 2 velocity peaks per cycle, 8 cycles,
  // of which the fades (sin^2 envelope) keep the first and last ones under the limit.
  EXPECT_GE(s.warnings, 8u);
  EXPECT_LE(s.warnings, 16u);
  std::uint64_t events = 0;
  daemon::rt::Sequenced<daemon::FaultRecord> e;
  while (rig.station().safety_events().pop(e)) {
    EXPECT_EQ(e.value.trip.code, FaultCode::LimitVelocity);
    ++events;
  }
  EXPECT_EQ(events, s.warnings) << "every warning is an event for the log";
}

TEST(SafetyActions, StopFadesTheRunOutToHoldAndHolds) {
  const auto cfg = rig_with_velocity_limit(TripAction::Stop);
  StationRig rig(cfg);
  rig.hydraulics_on();
  daemon::PlayRun run(1, daemon::RunKind::Play, sine_x1(cfg.fs_hz, 8.0), cfg);
  rig.start(run);
  ASSERT_TRUE(rig.run_until(8.0, [&] { return rig.status().fault != FaultCode::None; }));
  const auto at_latch = run.progress.load();
  EXPECT_EQ(rig.status().servo_mode, ServoMode::FadeOut);
  EXPECT_EQ(rig.finish(run), RunOutcome::Faulted);
  // The drive played on under the fade (arm_ramp_s): the run ended when it had faded out.
  EXPECT_NEAR(static_cast<double>(run.progress.load() - at_latch), cfg.servo.arm_ramp_s * cfg.fs_hz,
              3.0);
  const auto s = rig.status();
  EXPECT_EQ(s.fault, FaultCode::LimitVelocity);
  EXPECT_EQ(s.fault_record.trip.action, TripAction::Stop);
  EXPECT_EQ(s.servo_mode, ServoMode::Hold) << "the servo holds the table";
  EXPECT_LT(s.fault_record.null_tick, 0) << "a stop keeps the valves in closed loop";
  EXPECT_GE(s.fault_record.rest_tick, 0);
  EXPECT_EQ(rig.backend().supply_pressure_target(), cfg.hydraulics.supply_pressure_pa);
  EXPECT_FALSE(s.fault_record.cause_present);
}

TEST(SafetyActions, AbortNullsTheValvesInTheTickOfTheTrip) {
  const auto cfg = rig_with_velocity_limit(TripAction::Abort);
  StationRig rig(cfg);
  rig.hydraulics_on();
  daemon::PlayRun run(1, daemon::RunKind::Play, sine_x1(cfg.fs_hz, 8.0), cfg);
  rig.start(run);
  ASSERT_TRUE(rig.run_until(8.0, [&] { return rig.status().fault != FaultCode::None; }));
  const auto s = rig.status();
  EXPECT_EQ(s.fault_record.trip.action, TripAction::Abort);
  EXPECT_EQ(s.fault_record.null_tick, static_cast<std::int64_t>(s.fault_record.tick));
  EXPECT_EQ(s.servo_mode, ServoMode::Off);
  EXPECT_EQ(run.outcome.load(), RunOutcome::Faulted) << "the run ends at once";
  for (double u : rig.plant().applied_valve()) EXPECT_EQ(u, 0.0);
  EXPECT_EQ(rig.backend().supply_pressure_target(), cfg.hydraulics.supply_pressure_pa)
      << "abort leaves the pressure on";
}

TEST(SafetyActions, HydraulicsOffAlsoTakesThePressureAway) {
  const auto cfg = rig_with_velocity_limit(TripAction::HydraulicsOff);
  StationRig rig(cfg);
  rig.hydraulics_on();
  EXPECT_EQ(rig.status().supply_stage, daemon::SupplyStage::High);
  daemon::PlayRun run(1, daemon::RunKind::Play, sine_x1(cfg.fs_hz, 8.0), cfg);
  rig.start(run);
  ASSERT_TRUE(rig.run_until(8.0, [&] { return rig.status().fault != FaultCode::None; }));
  const auto s = rig.status();
  EXPECT_EQ(s.fault_record.trip.action, TripAction::HydraulicsOff);
  EXPECT_EQ(s.fault_record.null_tick, static_cast<std::int64_t>(s.fault_record.tick));
  EXPECT_EQ(rig.backend().supply_pressure_target(), 0.0);
  rig.run(1.5 * cfg.hydraulics.pressure_ramp_s);
  EXPECT_EQ(rig.status().supply_stage, daemon::SupplyStage::Off) << "measured, not asked";
}

TEST(SafetyActions, AStopEscalatesToTheEStopAndTheRecordKeepsTheFirstCause) {
  auto cfg = rig_with_velocity_limit(TripAction::Stop);
  // The e-stop is pressed 0.3 s into the fade of the stop trip (found below), for 1 s.
  StationRig probe(cfg);
  probe.hydraulics_on();
  daemon::PlayRun first(1, daemon::RunKind::Play, sine_x1(cfg.fs_hz, 8.0), cfg);
  probe.start(first);
  ASSERT_TRUE(probe.run_until(8.0, [&] { return probe.status().fault != FaultCode::None; }));
  const double stop_at = probe.status().fault_record.time_s;
  config::FaultEvent e = fault_event(cfg, stop_at + 0.3, config::FaultKind::EStop);
  e.duration_s = 1.0;
  cfg.backend.sim.faults.push_back(e);

  StationRig rig(cfg);
  rig.hydraulics_on();
  daemon::PlayRun run(1, daemon::RunKind::Play, sine_x1(cfg.fs_hz, 8.0), cfg);
  rig.start(run);
  ASSERT_TRUE(rig.run_until(8.0, [&] { return rig.status().servo_mode == ServoMode::Off; }));
  const auto s = rig.status();
  EXPECT_EQ(s.fault, FaultCode::LimitVelocity);
  EXPECT_EQ(s.fault_record.escalated_by, FaultCode::EStop);
  EXPECT_EQ(s.fault_record.trip.action, TripAction::HydraulicsOff);
  EXPECT_NEAR(rig.time_s(), stop_at + 0.3, 0.0025) << "within a tick of the press";
  EXPECT_EQ(rig.backend().supply_pressure_target(), 0.0);
  EXPECT_EQ(run.outcome.load(), RunOutcome::Faulted);
}

TEST(SafetyActions, ResetIsRefusedWhileTheEStopIsPressedAndClearsOnceReleased) {
  auto cfg = shipped_rig();
  config::FaultEvent e = fault_event(cfg, 6.0, config::FaultKind::EStop);
  e.duration_s = 2.0;
  cfg.backend.sim.faults.push_back(e);
  StationRig rig(cfg);
  rig.hydraulics_on();
  ASSERT_TRUE(rig.run_until(1.0, [&] { return rig.status().fault != FaultCode::None; }));
  const auto latched = rig.status().fault_record;
  EXPECT_EQ(latched.trip.code, FaultCode::EStop);
  EXPECT_NEAR(latched.time_s, 6.0, 0.0015) << "within one tick";
  EXPECT_EQ(latched.trip.action, TripAction::HydraulicsOff);
  const nlohmann::json j = daemon::fault_json(latched, cfg);
  EXPECT_EQ(j["fault"], "estop");
  EXPECT_EQ(j["action"], "hydraulics_off");
  EXPECT_TRUE(j["actuator"].is_null());
  EXPECT_EQ(j["null_ms"], 0.0) << "null in the tick it latched";
  EXPECT_NE(describe(cfg, latched).find("estop"), std::string::npos);
  rig.reset();  // 1.5 s: still pressed
  EXPECT_EQ(rig.status().fault, FaultCode::EStop) << "reset while the e-stop is pressed";
  EXPECT_TRUE(rig.status().fault_record.cause_present);
  rig.run(1.0);  // released at 8 s
  EXPECT_FALSE(rig.status().fault_record.cause_present);
  rig.post(daemon::StationCommandKind::Reset);
  EXPECT_EQ(rig.status().fault, FaultCode::None);
  rig.hydraulics_on();
  EXPECT_EQ(rig.status().servo_mode, ServoMode::Hold);
}

TEST(SafetyActions, ResetIsRefusedWhileAnLvdtStaysFrozen) {
  auto cfg = shipped_rig();
  config::FaultEvent e = fault_event(cfg, 6.0, config::FaultKind::SensorDropout, "T2_Z3");
  e.sensor = config::SensorKind::Displacement;
  e.mode = config::DropoutMode::Zero;
  cfg.backend.sim.faults.push_back(e);
  StationRig rig(cfg);
  rig.hydraulics_on();
  ASSERT_TRUE(rig.run_until(1.0, [&] { return rig.status().fault != FaultCode::None; }));
  const auto f = rig.status().fault_record;
  EXPECT_EQ(f.trip.actuator, cfg.actuator_index("T2_Z3")) << describe(cfg, f);
  const nlohmann::json j = daemon::fault_json(f, cfg);
  EXPECT_EQ(j["actuator"], "T2_Z3");
  EXPECT_EQ(j["sensor"], "displacement");
  EXPECT_EQ(j["candidates"], nlohmann::json::array({"T2_Z3"}));
  rig.reset();
  EXPECT_NE(rig.status().fault, FaultCode::None) << "the LVDT still reads zero";
  EXPECT_TRUE(rig.status().fault_record.cause_present);
}

TEST(SafetyActions, TheSupplyStageIsMeasured) {
  auto cfg = shipped_rig();
  config::FaultEvent e = fault_event(cfg, 7.0, config::FaultKind::SupplyLoss);
  e.pressure_pa = 1.3e6;  // the review's case: status said `high` at 1.3 MPa
  cfg.backend.sim.faults.push_back(e);
  StationRig rig(cfg);
  EXPECT_EQ(rig.status().supply_stage, daemon::SupplyStage::Off);
  cfg.hydraulics.pressure_ramp_s = 1.0;
  rig.backend().set_supply_pressure_target(cfg.hydraulics.low_pressure_pa);
  rig.run(cfg.hydraulics.pressure_ramp_s);
  EXPECT_EQ(rig.status().supply_stage, daemon::SupplyStage::Low);
  rig.run(cfg.hydraulics.low_to_high_delay_s);
  rig.post(daemon::StationCommandKind::Arm);
  rig.backend().set_supply_pressure_target(cfg.hydraulics.supply_pressure_pa);
  rig.run(1.5 * cfg.hydraulics.pressure_ramp_s);
  EXPECT_EQ(rig.status().supply_stage, daemon::SupplyStage::High);
  ASSERT_TRUE(rig.run_until(2.0, [&] { return rig.status().fault != FaultCode::None; }));
  EXPECT_EQ(rig.status().fault, FaultCode::SupplyLoss);
  rig.run(1.0);
  EXPECT_EQ(rig.status().supply_stage, daemon::SupplyStage::Off)
      << rig.plant().supply_pressure() / 1e6 << " MPa";
}

}  // namespace
}  // namespace shake::test::safety_actions_test
