// The chamber-wise valve reduces to the load-flow law; the laminar patch is C1 and exact outside.
#include <gtest/gtest.h>

#include <cmath>

#include "plant_sim/orifice.hpp"
#include "plant_sim/valve_model.hpp"

namespace shake::plant::orifice_test {
namespace {

TEST(Orifice, RegularisedSqrtIsExactOutsideTheLaminarRegionAndSmoothAtItsEdge) {
  const double lam = 2e5;
  for (double dp : {2e5, 1e6, 12.5e6, -3e6}) {
    EXPECT_DOUBLE_EQ(regularised_sqrt(dp, lam), std::copysign(std::sqrt(std::abs(dp)), dp));
  }
  const double eps = 1e-3;
  const double inside = regularised_sqrt(lam - eps, lam),
               outside = regularised_sqrt(lam + eps, lam);
  EXPECT_NEAR(outside - inside, 2 * eps * 0.5 / std::sqrt(lam), 1e-9);  // continuous, same slope
  const double slope_in =
      (regularised_sqrt(lam - eps, lam) - regularised_sqrt(lam - 3 * eps, lam)) / (2 * eps);
  EXPECT_NEAR(slope_in, 0.5 / std::sqrt(lam), 1e-6 / std::sqrt(lam));
  EXPECT_DOUBLE_EQ(regularised_sqrt(0.0, lam), 0.0);
  EXPECT_NEAR(regularised_sqrt(1.0, lam) - regularised_sqrt(-1.0, lam), 2 * 1.25 / std::sqrt(lam),
              1e-9);
}

TEST(Orifice, SymmetricChamberFlowsEqualTheLoadFlowFormula) {
  config::ValveConfig cfg;  // 400 L/min at 7 MPa
  const ValveParams v = ValveParams::from_config(cfg);
  const double ps = 25e6;
  for (double xv : {1.0, 0.3, -0.5}) {
    for (double pl : {0.0, 5e6, -8e6}) {
      const double pa = 0.5 * (ps + pl), pb = 0.5 * (ps - pl);
      const ChamberFlows q = chamber_flows(v.land_coeff, xv, ps, 0.0, pa, pb, v.laminar_dp_pa);
      const double load_flow = v.load_flow_gain() * xv * std::sqrt(ps - (xv > 0 ? pl : -pl));
      EXPECT_NEAR(q.into_a, load_flow, 1e-12) << xv << " " << pl;
      EXPECT_NEAR(-q.into_b, load_flow, 1e-12);  // what enters A leaves B
    }
  }
  // Rated point: full opening, no load, rated total drop -> rated flow.
  const ChamberFlows rated =
      chamber_flows(v.land_coeff, 1.0, 7e6, 0.0, 3.5e6, 3.5e6, v.laminar_dp_pa);
  EXPECT_NEAR(rated.into_a, 400.0 / 60000.0, 1e-12);
}

TEST(Orifice, CriticallyCentredValvePassesNothingAtNull) {
  const ChamberFlows q = chamber_flows(3e-6, 0.0, 25e6, 0.0, 14e6, 11e6, 2e5);
  EXPECT_EQ(q.into_a, 0.0);
  EXPECT_EQ(q.into_b, 0.0);
}

}  // namespace
}  // namespace shake::plant::orifice_test
