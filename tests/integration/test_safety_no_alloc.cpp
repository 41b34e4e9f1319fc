// The real ServoStation tick with its safety monitor allocates nothing: playing a drive, a
// warning, a trip and its latch, the ticks after it (the record, the cause, the rest).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "station_rig.hpp"
#include "support/no_alloc_guard.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test::safety_no_alloc_test {
namespace {

TEST(SafetyNoAlloc, TheStationTickWithTheMonitorAllocatesNothing) {
  auto cfg = shipped_rig();
  cfg.safety.dof_velocity_mps.limit = {0.05, 0.05, 0.05};  // warns on the drive below
  cfg.safety.dof_velocity_mps.action = config::TripAction::Indicate;
  config::FaultEvent e;
  e.kind = config::FaultKind::SensorBias;  // trips (sensor_implausible) 1.5 s into the run
  e.time_s = 7.0;
  e.actuator = "T1_Y2";
  e.actuator_index = cfg.actuator_index("T1_Y2");
  e.sensor = config::SensorKind::Displacement;
  e.bias = 5e-3;
  cfg.backend.sim.faults.push_back(e);
  StationRig rig(cfg);
  rig.hydraulics_on();
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(4000, 6);
  for (Eigen::Index i = 0; i < drive.rows(); ++i)
    drive(i, 1) = 0.01 * std::sin(2 * std::numbers::pi * 2.0 * static_cast<double>(i) / 1000.0);
  daemon::PlayRun run(1, daemon::RunKind::Play, drive, cfg);
  rig.start(run);
  {
    NoAllocGuard guard("3000 station ticks: drive, warnings, a sensor trip and after");
    for (int i = 0; i < 3000; ++i) rig.tick();
  }
  const auto s = rig.status();
  EXPECT_GT(s.warnings, 0u) << "the warning path ran";
  EXPECT_EQ(s.fault, daemon::FaultCode::SensorImplausible) << "the trip path ran";
  EXPECT_GE(s.fault_record.rest_tick, 0) << "the ticks after the trip ran";
}

// Four tables, 32 actuators and 24 channels (sim-array4.yaml), every DOF of table 3 driven:
// the station's tick, the monitor and the record of 24 channels allocate nothing either.
TEST(SafetyNoAlloc, FourTablesAndTwentyFourChannelsAllocateNothing) {
  const auto cfg = shipped_rig("sim-array4.yaml");
  StationRig rig(cfg);
  rig.hydraulics_on();
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(3000, 24);
  for (Eigen::Index i = 0; i < drive.rows(); ++i) {
    const double s = std::sin(2 * std::numbers::pi * 2.0 * static_cast<double>(i) / 1000.0);
    for (Eigen::Index c = 12; c < 15; ++c) drive(i, c) = 0.005 * s;  // X3 Y3 Z3, m
    for (Eigen::Index c = 15; c < 18; ++c) drive(i, c) = 0.001 * s;  // RX3 RY3 RZ3, rad
  }
  daemon::PlayRun run(1, daemon::RunKind::Play, drive, cfg);
  rig.start(run);
  {
    NoAllocGuard guard("2000 station ticks of a 32-actuator, 24-channel rig");
    for (int i = 0; i < 2000; ++i) rig.tick();
  }
  EXPECT_EQ(rig.status().fault, daemon::FaultCode::None);
  EXPECT_GT(run.progress.load(), 0);
}

}  // namespace
}  // namespace shake::test::safety_no_alloc_test
