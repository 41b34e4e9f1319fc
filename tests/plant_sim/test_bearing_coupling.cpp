// The summed matrix form of the bearings equals the bearing-by-bearing model.
#include <gtest/gtest.h>

#include "plant_sim/bearing_coupling.hpp"
#include "plant_sim/plant_test_support.hpp"
#include "plant_sim/rig_model.hpp"

namespace shake::plant::bearing_coupling_test {
namespace {

TEST(BearingCoupling, MatrixFormEqualsTheSumOverBearings) {
  const RigParams p = RigParams::from_config(test::shipped_rig("sim.yaml"));
  std::srand(3);
  std::vector<Vec6> q(3), v(3);
  for (int b = 0; b < 3; ++b) {
    q[static_cast<std::size_t>(b)] = 1e-3 * Vec6::Random();
    v[static_cast<std::size_t>(b)] = 1e-2 * Vec6::Random();
  }
  std::vector<Vec6> direct(3, Vec6::Zero());
  for (const BearingParams& br : p.bearings) {
    const auto t = static_cast<std::size_t>(br.table);
    const Vec3 f = bearing_force(br, q[t], v[t], q[2], v[2]);
    direct[2] += wrench_of(f, br.on_specimen);
    direct[t] -= wrench_of(f, br.on_platform);
  }
  const SpecimenCoupling& c = p.coupling;
  Vec6 ws = c.preload - c.k_ss * q[2] - c.c_ss * v[2];
  for (const TableCoupling& t : c.tables) {
    const auto i = static_cast<std::size_t>(t.table);
    ws += t.a * q[i] + t.b * v[i];
    const Vec6 wt =
        t.preload - t.k_tt * q[i] - t.c_tt * v[i] + t.a.transpose() * q[2] + t.b.transpose() * v[2];
    EXPECT_TRUE(wt.isApprox(direct[i], 1e-12)) << wt.transpose() << "\n" << direct[i].transpose();
  }
  EXPECT_TRUE(ws.isApprox(direct[2], 1e-12)) << ws.transpose() << "\n" << direct[2].transpose();
  EXPECT_EQ(c.tables.size(), 2u);
}

}  // namespace
}  // namespace shake::plant::bearing_coupling_test
