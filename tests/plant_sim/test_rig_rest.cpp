// The assembled rig at rest: static equilibrium, and with the valves at null it stays put but
// for the creep that cross-piston leakage implies.
#include <gtest/gtest.h>

#include <vector>

#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"
#include "plant_sim/static_equilibrium.hpp"

namespace shake::plant::rig_rest_test {
namespace {

double vertical_load_per_actuator(const config::RigConfig& rig) {
  const double specimen = rig.specimen ? rig.specimen->mass_kg / 2.0 : 0.0;
  return (rig.tables[0].platform.mass_kg + specimen) * rig.gravity_mps2 / 4.0;
}

TEST(RigRest, RestStateIsAStaticEquilibrium) {
  for (const char* name : {"sim.yaml", "sim-bare.yaml"}) {
    const config::RigConfig rig = test::shipped_rig(name);
    Plant plant(rig, {.initial_supply_pa = 25e6});
    for (int b = 0; b < plant.params().body_count(); ++b) {
      const Vec6 a = plant.acceleration(b);
      EXPECT_LT(a.norm(), 1e-9) << name << " body " << b;
    }
    // Vertical actuators carry platform + half the specimen; horizontal ones carry nothing.
    const Eigen::VectorXd f = rest_actuator_forces(plant.params());
    for (int i = 0; i < plant.actuator_count(); ++i) {
      const bool vertical =
          plant.params().actuators[static_cast<std::size_t>(i)].jacobian[2] > 0.99;
      EXPECT_NEAR(f[i], vertical ? vertical_load_per_actuator(rig) : 0.0, 1e-6) << name << " " << i;
    }
  }
}

TEST(RigRest, BearingPreloadsCarryTheSpecimenWeight) {
  const config::RigConfig rig = test::shipped_rig("sim.yaml");
  const RigParams p = RigParams::from_config(rig);
  ASSERT_EQ(p.bearings.size(), 8u);
  Vec3 total = Vec3::Zero();
  for (const auto& b : p.bearings) total += b.preload_n;
  EXPECT_NEAR(total.z(), rig.specimen->mass_kg * rig.gravity_mps2, 1e-6);
  EXPECT_NEAR(total.head<2>().norm(), 0.0, 1e-6);
}

class RigRestCreep : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

TEST_P(RigRestCreep, ValvesAtNullHoldThePlatformsButForLeakageCreep) {
  const auto [name, supply] = GetParam();
  const config::RigConfig rig = test::shipped_rig(name);
  Plant plant(rig, {.initial_supply_pa = supply});
  plant.set_supply_target(supply);
  const std::vector<double> null(static_cast<std::size_t>(plant.actuator_count()), 0.0);
  const int ticks = 1000;
  for (int k = 0; k < ticks; ++k) plant.step(null);
  const double t = ticks * plant.tick_s();
  // Steady creep: the valve passes nothing, so the leakage Cl dp from A to B must be made up by
  // the piston: A v = -Cl dp with dp = F / A  ->  v = -Cl F / A^2.
  const double a = rig.actuator.area_m2;
  const double creep =
      -rig.actuator.leakage_m3ps_per_pa * vertical_load_per_actuator(rig) / (a * a);
  for (int table = 0; table < 2; ++table) {
    const Vec6 q = plant.pose(table);
    EXPECT_NEAR(q[2], creep * t, 0.05 * std::abs(creep * t)) << name;
    EXPECT_LT(q.head<2>().norm(), 1e-9);
    EXPECT_LT(q.tail<3>().norm(), 1e-9);
    EXPECT_NEAR(plant.velocity(table)[2], creep, 0.02 * std::abs(creep));
  }
  if (rig.specimen) {
    EXPECT_NEAR(plant.pose(2)[2], plant.pose(0)[2], 1e-6);  // the specimen rides along
  }
}

// 25 MPa: hydraulics on; 0: off, the trapped oil holds the tables just as well.
INSTANTIATE_TEST_SUITE_P(Rigs, RigRestCreep,
                         ::testing::Combine(::testing::Values("sim.yaml", "sim-bare.yaml"),
                                            ::testing::Values(25e6, 0.0)));

TEST(RigRest, SupplyRampsToItsTargetInTheConfiguredTime) {
  const config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  Plant plant(rig);
  EXPECT_EQ(plant.supply_pressure(), 0.0);
  plant.set_supply_target(rig.hydraulics.supply_pressure_pa);
  const std::vector<double> null(16, 0.0);
  const int half = static_cast<int>(0.5 * rig.hydraulics.pressure_ramp_s / plant.tick_s());
  for (int k = 0; k < half; ++k) plant.step(null);
  EXPECT_NEAR(plant.supply_pressure(), 0.5 * rig.hydraulics.supply_pressure_pa, 0.02 * 25e6);
  for (int k = 0; k < 2 * half; ++k) plant.step(null);
  EXPECT_NEAR(plant.supply_pressure(), rig.hydraulics.supply_pressure_pa, 1e3);
}

}  // namespace
}  // namespace shake::plant::rig_rest_test
