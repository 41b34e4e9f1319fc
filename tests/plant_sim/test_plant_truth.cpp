// backend.sim.plant_scale: the simulator's rig is the file's with these factors; the file's own
// values, which the controller reads, stay.
#include <gtest/gtest.h>

#include "plant_sim/plant_truth.hpp"
#include "support/shipped_rig.hpp"

namespace shake::plant::plant_truth_test {
namespace {

TEST(PlantTruth, EachFactorScalesItsParameterAndNothingElse) {
  const config::RigConfig file = test::shipped_rig("sim.yaml");
  EXPECT_EQ(simulated_truth(file), file) << "factors of 1: the file itself";
  config::RigConfig rig = file;
  rig.backend.sim.plant_scale = {.friction = 1.5,
                                 .bulk_modulus = 0.7,
                                 .specimen_mass = 1.2,
                                 .valve_bandwidth = 0.7,
                                 .accelerometer_gain = 1.05};
  const config::RigConfig truth = simulated_truth(rig);
  EXPECT_DOUBLE_EQ(truth.actuator.coulomb_friction_n, 1.5 * file.actuator.coulomb_friction_n);
  EXPECT_DOUBLE_EQ(truth.actuator.viscous_friction_nspm, 1.5 * file.actuator.viscous_friction_nspm);
  EXPECT_DOUBLE_EQ(truth.hydraulics.bulk_modulus_pa, 0.7 * file.hydraulics.bulk_modulus_pa);
  EXPECT_DOUBLE_EQ(truth.specimen->mass_kg, 1.2 * file.specimen->mass_kg);
  EXPECT_DOUBLE_EQ(truth.actuator.valve.natural_frequency_hz,
                   0.7 * file.actuator.valve.natural_frequency_hz);
  // The rest, and the controller's settings, as in the file.
  config::RigConfig back = truth;
  back.actuator = file.actuator;
  back.hydraulics = file.hydraulics;
  back.specimen = file.specimen;
  back.backend.sim.plant_scale = {};
  EXPECT_EQ(back, file);
  EXPECT_EQ(truth.servo, file.servo);
  // The bare tables have no specimen to scale.
  config::RigConfig bare = test::shipped_rig("sim-bare.yaml");
  bare.backend.sim.plant_scale.specimen_mass = 2.0;
  EXPECT_FALSE(simulated_truth(bare).specimen.has_value());
}

}  // namespace
}  // namespace shake::plant::plant_truth_test
