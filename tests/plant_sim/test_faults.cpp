// Timed faults from the config: sensor dropouts and bias, a stuck spool, a supply loss.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"

namespace shake::plant::faults_test {
namespace {

using config::DropoutMode;
using config::FaultKind;
using config::SensorKind;

config::FaultEvent event(const config::RigConfig& rig, double t, FaultKind kind,
                         const char* actuator) {
  config::FaultEvent e;
  e.time_s = t;
  e.kind = kind;
  e.actuator = actuator;
  e.actuator_index = rig.actuator_index(actuator);
  return e;
}

config::RigConfig faulty_rig() {
  config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  auto& f = rig.backend.sim.faults;
  auto e = event(rig, 0.1, FaultKind::SensorDropout, "T1_X1");
  e.sensor = SensorKind::Displacement, e.mode = DropoutMode::NaN;
  f.push_back(e);
  e = event(rig, 0.1, FaultKind::SensorDropout, "T1_Y1");
  e.sensor = SensorKind::Pressure, e.mode = DropoutMode::Zero;
  f.push_back(e);
  e = event(rig, 0.1, FaultKind::SensorDropout, "T1_Z1");
  e.sensor = SensorKind::Acceleration, e.mode = DropoutMode::Stuck;
  f.push_back(e);
  e = event(rig, 0.1, FaultKind::SensorBias, "T1_X2");
  e.sensor = SensorKind::Displacement, e.bias = 2e-3;
  f.push_back(e);
  f.push_back(event(rig, 0.2, FaultKind::ValveStuck, "T2_X1"));
  e = event(rig, 0.3, FaultKind::SupplyLoss, "");
  e.actuator_index = -1, e.pressure_pa = 2e6;
  f.push_back(e);
  return rig;
}

struct Frame {
  std::array<double, 16> d{}, p{}, a{};
};

Frame read(Plant& plant) {
  Frame f;
  SensorOutputs out{f.d, f.p, f.a, 0.0};
  plant.sample(out);
  return f;
}

TEST(Faults, FireAtTheirTimesAfterTheFaultClockStarts) {
  const config::RigConfig rig = faulty_rig();
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  std::vector<double> u(16, 0.0);
  // Without the fault clock nothing fires, however long it runs.
  for (int k = 0; k < 400; ++k) plant.step(u);
  const auto x1 = static_cast<std::size_t>(rig.actuator_index("T1_X1"));
  const auto x2 = static_cast<std::size_t>(rig.actuator_index("T1_X2"));
  const auto y1 = static_cast<std::size_t>(rig.actuator_index("T1_Y1"));
  const auto z1 = static_cast<std::size_t>(rig.actuator_index("T1_Z1"));
  Frame f = read(plant);
  EXPECT_TRUE(std::isfinite(f.d[x1]));
  EXPECT_NE(f.p[y1], 0.0);

  plant.start_fault_clock();
  for (int k = 0; k < 50; ++k) plant.step(u);  // 0.05 s: still healthy
  EXPECT_TRUE(std::isfinite(read(plant).d[x1]));
  for (int k = 0; k < 60; ++k) plant.step(u);  // 0.11 s
  f = read(plant);
  EXPECT_TRUE(std::isnan(f.d[x1]));
  EXPECT_EQ(f.p[y1], 0.0);
  const double stuck = f.a[z1];
  EXPECT_NEAR(f.d[x2] - plant.elongation(static_cast<int>(x2)), 2e-3, 1e-4);  // bias + noise
  u[z1] = 0.3;  // the Z1 corner accelerates, its accelerometer does not notice
  for (int k = 0; k < 20; ++k) {
    plant.step(u);
    EXPECT_EQ(read(plant).a[z1], stuck);  // frozen at its last reading
  }
  EXPECT_GT(std::abs(plant.acceleration(0)[2]), 0.1);
}

TEST(Faults, AFaultWithADurationEndsAfterIt) {
  config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  auto e = event(rig, 0.1, FaultKind::SensorDropout, "T1_X1");
  e.sensor = SensorKind::Displacement, e.mode = DropoutMode::NaN, e.duration_s = 0.1;
  rig.backend.sim.faults.push_back(e);
  e = event(rig, 0.1, FaultKind::SensorBias, "T1_X2");
  e.sensor = SensorKind::Displacement, e.bias = 2e-3, e.duration_s = 0.1;
  rig.backend.sim.faults.push_back(e);
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  std::vector<double> u(16, 0.0);
  const auto x1 = static_cast<std::size_t>(rig.actuator_index("T1_X1"));
  const auto x2 = static_cast<std::size_t>(rig.actuator_index("T1_X2"));
  plant.start_fault_clock();
  for (int k = 0; k < 150; ++k) plant.step(u);  // 0.15 s: in force
  Frame f = read(plant);
  EXPECT_TRUE(std::isnan(f.d[x1]));
  EXPECT_NEAR(f.d[x2] - plant.elongation(static_cast<int>(x2)), 2e-3, 1e-4);
  for (int k = 0; k < 100; ++k) plant.step(u);  // 0.25 s: over
  f = read(plant);
  EXPECT_NEAR(f.d[x1] - plant.elongation(static_cast<int>(x1)), 0.0, 1e-4);
  EXPECT_NEAR(f.d[x2] - plant.elongation(static_cast<int>(x2)), 0.0, 1e-4);
}

TEST(Faults, StuckSpoolIgnoresItsCommand) {
  const config::RigConfig rig = faulty_rig();
  const int stuck = rig.actuator_index("T2_X1"), healthy = rig.actuator_index("T2_X2");
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  plant.start_fault_clock();
  std::vector<double> u(16, 0.0);
  for (int k = 0; k < 250; ++k) plant.step(u);  // past the 0.2 s fault
  const auto spool = [&](int i) { return plant.state()[RigParams::actuator_index(i)]; };
  const double before = spool(stuck);
  u[static_cast<std::size_t>(stuck)] = u[static_cast<std::size_t>(healthy)] = 0.5;
  for (int k = 0; k < 20; ++k) plant.step(u);
  EXPECT_EQ(spool(stuck), before);
  EXPECT_NEAR(spool(healthy), 0.5, 0.01);  // 120 Hz spool settles in 20 ms
}

TEST(Faults, SupplyLossDropsThePressureAndHoldsItDownWhateverTheTarget) {
  const config::RigConfig rig = faulty_rig();
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  plant.start_fault_clock();
  const std::vector<double> u(16, 0.0);
  for (int k = 0; k < 1500; ++k) plant.step(u);  // 0.3 s + (25 - 2) MPa at 25 MPa/s + margin
  EXPECT_NEAR(plant.supply_pressure(), 2e6, 2e4);
  plant.set_supply_target(25e6);
  for (int k = 0; k < 200; ++k) plant.step(u);
  EXPECT_NEAR(plant.supply_pressure(), 2e6, 2e4);
  // Valves at null: the trapped oil still holds the tables (leakage creep only).
  EXPECT_GT(plant.pose(0)[2], -2e-3);
}

TEST(Faults, NonFiniteCommandIsTakenAsNull) {
  const config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  Plant plant(rig, {.initial_supply_pa = 25e6});
  std::vector<double> u(16, std::nan(""));
  plant.step(u);
  for (double v : plant.applied_valve()) EXPECT_EQ(v, 0.0);
}

}  // namespace
}  // namespace shake::plant::faults_test
