// Every simulated fault kind injected from outside during an earthquake drive in closed loop:
// the right trip, the right actuator, within its bound; valves at null within 20 ms; no
// actuator beyond its stroke; the table at rest. The real ServoStation, ticked on the test
// thread (station_rig.hpp) so that the plant's truth can be checked every tick.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "safety_support.hpp"
#include "station_rig.hpp"

namespace shake::test::safety_faults_test {
namespace {

using config::DropoutMode;
using config::FaultKind;
using config::SensorKind;
using control::safety::Evidence;
using daemon::FaultCode;

struct FaultCase {
  std::string label;
  std::string config = "sim.yaml";
  FaultKind kind = FaultKind::SensorDropout;
  std::string actuator;  ///< empty for rig-wide faults
  SensorKind sensor = SensorKind::Displacement;
  DropoutMode mode = DropoutMode::Stuck;
  double bias = 0;
  double pressure_pa = 0;
  bool frozen_test = true;       ///< false: frozen_ticks 0, the model-based tests alone
  std::vector<FaultCode> codes;  ///< any of these is the right trip
  double bound_ms = 100;         ///< detection within
};

std::string name_of(const ::testing::TestParamInfo<FaultCase>& info) {
  return info.param.label;
}

/// The reference drive, the tick of its strongest motion, and the rig with the fault at it.
struct Scenario {
  config::RigConfig rig;
  Eigen::MatrixXd drive;
  double fault_time_s = 0;
};

constexpr double kPressuriseS = 5.5;  ///< StationRig::hydraulics_on, then the run starts

Scenario scenario(const FaultCase& c) {
  Scenario s{shipped_rig(c.config), {}, 0};
  const auto reference = shipped_earthquake(s.rig, kElCentro, 0.6);
  s.drive = displacement_drive(reference, s.rig.gravity_mps2);
  Eigen::Index strongest = 0;
  s.drive.col(0).cwiseAbs().maxCoeff(&strongest);
  // A little before the largest X1 displacement: the table is moving fast there.
  s.fault_time_s = kPressuriseS + 0.002 + static_cast<double>(strongest) / s.rig.fs_hz - 0.3;
  config::FaultEvent e = fault_event(s.rig, s.fault_time_s, c.kind, c.actuator);
  e.sensor = c.sensor;
  e.mode = c.mode;
  e.bias = c.bias;
  e.pressure_pa = c.pressure_pa;
  s.rig.backend.sim.faults.push_back(e);
  if (!c.frozen_test) s.rig.safety.plausibility.frozen_ticks = 0;
  return s;
}

class SafetyFaults : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SafetyFaults, TripsRightAndBringsTheTableToRestInsideTheStroke) {
  const FaultCase& c = GetParam();
  Scenario s = scenario(c);
  StationRig rig(s.rig);
  rig.hydraulics_on();
  ASSERT_EQ(rig.status().fault, FaultCode::None) << describe(s.rig, rig.status().fault_record);
  daemon::PlayRun run(1, daemon::RunKind::Play, s.drive, s.rig);
  rig.start(run);
  ASSERT_TRUE(rig.run_until(s.fault_time_s + 2.0 - rig.time_s(),
                            [&] { return rig.status().fault != FaultCode::None; }))
      << c.label << ": nothing latched within 2 s of the fault";
  const daemon::FaultRecord at_latch = rig.status().fault_record;
  rig.run_until(3.0, [&] { return rig.status().fault_record.rest_tick >= 0; });
  rig.run(0.5);  // and it stays there
  const daemon::FaultRecord f = rig.status().fault_record;

  EXPECT_NE(std::find(c.codes.begin(), c.codes.end(), f.trip.code), c.codes.end())
      << c.label << ": latched " << describe(s.rig, f);
  if (!c.actuator.empty()) {
    const int expected = s.rig.actuator_index(c.actuator);
    EXPECT_EQ(f.trip.actuator, expected) << c.label << ": " << describe(s.rig, f);
    EXPECT_TRUE((f.trip.candidates >> expected) & 1u) << c.label;
  }
  EXPECT_EQ(run.outcome.load(), daemon::RunOutcome::Faulted);
  const double detect_ms = 1e3 * (f.time_s - s.fault_time_s);
  EXPECT_GE(detect_ms, 0.0) << c.label << ": latched before the fault";
  EXPECT_LE(detect_ms, c.bound_ms) << c.label << ": " << describe(s.rig, f);
  ASSERT_GE(f.null_tick, 0) << c.label << ": valves never at null";
  const auto null_ms = static_cast<double>(f.null_tick - static_cast<std::int64_t>(f.tick));
  EXPECT_LE(null_ms, 20.0) << c.label;
  ASSERT_GE(f.rest_tick, 0) << c.label << ": the table never came to rest";
  const auto rest_ms = static_cast<double>(f.rest_tick - static_cast<std::int64_t>(f.tick));
  EXPECT_LT(rig.worst_overtravel(), 0.0) << c.label << ": an actuator went beyond its stroke";
  EXPECT_LT(rig.fastest_actuator(), 0.02) << c.label << ": not at rest (truth)";
  EXPECT_EQ(at_latch.trip.code, f.trip.code);
  if (f.trip.action == config::TripAction::HydraulicsOff) {
    EXPECT_EQ(rig.backend().supply_pressure_target(), 0.0) << c.label;
  }
  std::printf(
      "%-26s %-40s detected %6.1f ms, valves null %3.0f ms, at rest %5.0f ms, "
      "overtravel margin %5.1f mm\n",
      c.label.c_str(), describe(s.rig, f).c_str(), detect_ms, null_ms, rest_ms,
      -1e3 * rig.worst_overtravel());
}

FaultCase dropout(std::string label, const char* act, SensorKind sensor, DropoutMode mode,
                  std::vector<FaultCode> codes, bool frozen_test = true) {
  FaultCase c;
  c.label = std::move(label);
  c.actuator = act;
  c.sensor = sensor;
  c.mode = mode;
  c.codes = std::move(codes);
  c.frozen_test = frozen_test;
  return c;
}

FaultCase bias(std::string label, const char* act, SensorKind sensor, double b) {
  FaultCase c;
  c.label = std::move(label);
  c.kind = FaultKind::SensorBias;
  c.actuator = act;
  c.sensor = sensor;
  c.bias = b;
  c.codes = {FaultCode::SensorImplausible};
  return c;
}

FaultCase rig_wide(std::string label, FaultKind kind, FaultCode code, double pressure = 0) {
  FaultCase c;
  c.label = std::move(label);
  c.kind = kind;
  c.pressure_pa = pressure;
  c.codes = {code};
  return c;
}

/// The supply falls at the rate of its ramp (25 MPa/s on the shipped rigs): the guard sees
/// it when it is min_fraction below the supply, (1 - 0.85) 25 MPa / 25 MPa/s = 150 ms later.
FaultCase supply(std::string label, double pressure) {
  FaultCase c = rig_wide(std::move(label), FaultKind::SupplyLoss, FaultCode::SupplyLoss, pressure);
  c.bound_ms = 160;
  return c;
}

const auto kFrozenOrImplausible =
    std::vector<FaultCode>{FaultCode::SensorFrozen, FaultCode::SensorImplausible};

std::vector<FaultCase> cases() {
  using S = SensorKind;
  using M = DropoutMode;
  std::vector<FaultCase> v = {
      dropout("LvdtStuck", "T1_X1", S::Displacement, M::Stuck, kFrozenOrImplausible),
      dropout("LvdtNaN", "T1_X1", S::Displacement, M::NaN, {FaultCode::SensorInvalid}),
      dropout("LvdtZero", "T1_X1", S::Displacement, M::Zero, kFrozenOrImplausible),
      dropout("LvdtFullScale", "T1_X1", S::Displacement, M::FullScale,
              {FaultCode::SensorSaturated}),
      bias("LvdtBias5mm", "T1_X1", S::Displacement, 5e-3),
      dropout("AccelStuck", "T1_Z2", S::Acceleration, M::Stuck, kFrozenOrImplausible),
      dropout("AccelZero", "T1_Z2", S::Acceleration, M::Zero, kFrozenOrImplausible),
      dropout("AccelFullScale", "T1_Z2", S::Acceleration, M::FullScale,
              {FaultCode::SensorSaturated}),
      bias("AccelBias0p1g", "T1_Z2", S::Acceleration, 0.1),
      dropout("PressureStuck", "T2_Y1", S::Pressure, M::Stuck, {FaultCode::SensorFrozen}),
      dropout("PressureZero", "T2_Y1", S::Pressure, M::Zero, {FaultCode::SensorFrozen}),
      dropout("PressureFullScale", "T2_Y1", S::Pressure, M::FullScale,
              {FaultCode::SensorSaturated}),
      // The model-based tests alone (frozen_ticks 0): a transducer without noise to flicker.
      dropout("LvdtStuckModel", "T1_X1", S::Displacement, M::Stuck, {FaultCode::SensorImplausible},
              false),
      dropout("LvdtZeroModel", "T1_X1", S::Displacement, M::Zero, {FaultCode::SensorImplausible},
              false),
      // On an actuator that moves (a dead accelerometer shows once its motion passes the parity
      // threshold: the vertical motion of this record is small).
      dropout("AccelStuckModel", "T1_X2", S::Acceleration, M::Stuck, {FaultCode::SensorImplausible},
              false),
      dropout("AccelZeroModel", "T1_X2", S::Acceleration, M::Zero, {FaultCode::SensorImplausible},
              false),
      supply("SupplyPartial", 15e6),
      supply("SupplyTotal", 0.0),
      rig_wide("EStop", FaultKind::EStop, FaultCode::EStop),
      rig_wide("PressureSwitch", FaultKind::PressureSwitch, FaultCode::SupplyNotOk),
  };
  FaultCase valve;
  valve.label = "ValveStuck";
  valve.kind = FaultKind::ValveStuck;
  valve.actuator = "T2_X1";
  valve.codes = {FaultCode::ValveStuck};
  v.push_back(valve);
  // The same on the bare tables (a different platform, the same tests and thresholds).
  for (FaultCase c : std::vector<FaultCase>{v[0], v[4], v[8], v[16], valve}) {
    c.config = "sim-bare.yaml";
    c.label += "Bare";
    v.push_back(c);
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(EveryKind, SafetyFaults, ::testing::ValuesIn(cases()), name_of);

}  // namespace
}  // namespace shake::test::safety_faults_test
