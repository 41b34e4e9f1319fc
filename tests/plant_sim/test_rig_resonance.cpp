// Open-loop valve -> table acceleration of the whole rig: the X oil-column resonance of the
// bare tables at sqrt(k_h / m); with the 13 t specimen on its elastomeric bearings, the two
// roots of platform-on-oil-column plus specimen-on-bearings, the lower one inside the band.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"

namespace shake::plant::rig_resonance_test {
namespace {

// Table-1 X acceleration amplitude when all four X valves of both tables move in phase.
double x_response(const config::RigConfig& rig, double f) {
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  std::vector<int> along_x;
  for (int i = 0; i < plant.actuator_count(); ++i) {
    if (plant.params().actuators[static_cast<std::size_t>(i)].jacobian[0] > 0.99)
      along_x.push_back(i);
  }
  std::vector<double> u(16, 0.0), accel;
  for (int k = 0; k < 1500; ++k) {
    const double c = 0.02 * std::sin(2.0 * std::numbers::pi * f * k * plant.tick_s());
    for (int i : along_x) u[static_cast<std::size_t>(i)] = c;
    plant.step(u);
    accel.push_back(plant.acceleration(0)[0]);
  }
  return test::amplitude_at(accel, plant.tick_s(), f);
}

double x_resonance(const config::RigConfig& rig, double lo_hz = 5.0, double hi_hz = 30.0) {
  return test::peak_frequency([&](double f) { return x_response(rig, f); }, lo_hz, hi_hz, 1.0, 0.2);
}

/// The first local maximum of valve -> table velocity (acceleration / f) above lo_hz: the
/// lowest resonance, which the acceleration's rise with f would hide from a plain peak search.
double lowest_x_resonance(const config::RigConfig& rig, double lo_hz, double hi_hz) {
  const double step = 0.25;
  double previous = 0.0, before = 0.0;
  for (double f = lo_hz; f <= hi_hz; f += step) {
    const double velocity = x_response(rig, f) / f;
    if (f > lo_hz + step && previous > before && previous > velocity) return f - step;
    before = previous;
    previous = velocity;
  }
  return hi_hz;
}

TEST(RigResonance, BareXResonanceIsTheOilColumnOfTwoActuatorsOnThePlatform) {
  const config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  const Plant plant(rig);
  const double k_h = plant.params().actuators[4].params.hydraulic_stiffness(0.0);
  const double f_h =
      std::sqrt(2.0 * k_h / rig.tables[0].platform.mass_kg) / (2.0 * std::numbers::pi);
  EXPECT_NEAR(f_h, 22.7, 0.1);
  EXPECT_NEAR(x_resonance(rig), f_h, 0.05 * f_h);
}

TEST(RigResonance, SpecimenAddsTheLoadedModeInsideTheBandBelowTheOilColumn) {
  // 2-DOF estimate with both tables moving alike: each platform on 2 k_h, carrying half the
  // specimen on half of all its bearings (pitch coupling ignored).
  const config::RigConfig loaded = test::shipped_rig("sim.yaml");
  const auto& specimen = *loaded.specimen;
  const double m1 = loaded.tables[0].platform.mass_kg, m2 = 0.5 * specimen.mass_kg;
  const double k1 = 2.0 * Plant(loaded).params().actuators[4].params.hydraulic_stiffness(0.0);
  const double k2 =
      2.0 * (specimen.bearings_of(0).stiffness_npm[0] + specimen.bearings_of(1).stiffness_npm[0]);
  const double b = (k1 + k2) / m1 + k2 / m2, c = k1 * k2 / (m1 * m2);
  const auto root_hz = [&](double sign) {
    return std::sqrt(0.5 * (b + sign * std::sqrt(b * b - 4 * c))) / (2.0 * std::numbers::pi);
  };
  const double f_low = root_hz(-1.0), f_high = root_hz(+1.0);
  EXPECT_GT(f_high, f_low);
  // The loaded mode: table and specimen in phase on the oil column, in the band.
  const double f_loaded = lowest_x_resonance(loaded, 2.0, 15.0);
  const double f_bare = x_resonance(test::shipped_rig("sim-bare.yaml"));
  EXPECT_LT(f_loaded, 0.8 * f_bare);
  EXPECT_LE(f_loaded, 20.0);
  EXPECT_GE(f_loaded, 2.0);
  EXPECT_NEAR(f_loaded, f_low, 0.15 * f_low) << "2-DOF estimate " << f_low;
  // Table 1's platform against its oil column and its fixed bearings, the specimen nearly
  // still (the 2-DOF's upper root averages the two tables' bearings: too low for table 1).
  const double f_platform = x_resonance(loaded, 15.0, 45.0);
  const double f_fixed = std::sqrt((k1 + 4.0 * specimen.bearings_of(0).stiffness_npm[0]) / m1) /
                         (2 * std::numbers::pi);
  EXPECT_GT(f_platform, f_high);
  EXPECT_NEAR(f_platform, f_fixed, 0.1 * f_fixed)
      << "platform on oil column + bearings " << f_fixed;
}

}  // namespace
}  // namespace shake::plant::rig_resonance_test
