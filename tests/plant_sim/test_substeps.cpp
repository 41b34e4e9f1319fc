// The configured substep count is accurate: halving the step changes a 1 s response < 1 %.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"

namespace shake::plant::substeps_test {
namespace {

// Table poses over 1 s of a vigorous open-loop drive (X, Y and Z valves, several frequencies),
// or (hard) a bang-bang drive at full opening that slams the pistons into their end stops.
std::vector<Vec6> response(const config::RigConfig& rig, int substeps, bool hard) {
  Plant plant(rig, {.initial_supply_pa = 25e6, .substeps = substeps});
  plant.set_supply_target(25e6);
  std::vector<double> u(16, 0.0);
  std::vector<Vec6> poses;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * plant.tick_s();
    for (int i = 0; i < 16; ++i) {
      const double phase = 0.4 * i;
      u[static_cast<std::size_t>(i)] = hard
                                           ? (std::sin(2 * M_PI * 2.0 * t + phase) > 0 ? 1.0 : -1.0)
                                           : 0.3 * std::sin(2 * M_PI * 3.0 * t + phase) +
                                                 0.1 * std::sin(2 * M_PI * 17.0 * t + 2 * phase);
    }
    plant.step(u);
    poses.push_back(plant.pose(0));
  }
  return poses;
}

TEST(Substeps, HalvingTheStepChangesTheResponseByLessThanOnePercent) {
  for (const bool hard : {false, true}) {
    for (const char* name : {"sim.yaml", "sim-bare.yaml"}) {
      const config::RigConfig rig = test::shipped_rig(name);
      const int n = rig.backend.sim.substeps;
      const auto coarse = response(rig, n, hard), fine = response(rig, 2 * n, hard);
      double worst = 0, peak = 0;
      for (std::size_t k = 0; k < coarse.size(); ++k) {
        worst = std::max(worst, (coarse[k] - fine[k]).head<3>().lpNorm<Eigen::Infinity>());
        peak = std::max(peak, fine[k].head<3>().lpNorm<Eigen::Infinity>());
      }
      EXPECT_GT(peak, 5e-3) << name;  // the drive really moves the table
      EXPECT_LT(worst, 0.01 * peak) << name << " substeps " << n << " hard " << hard;
    }
  }
}

}  // namespace
}  // namespace shake::plant::substeps_test
