// Turbulent orifice flow of a critically-centred 4-way servo valve, chamber by chamber.
//
// Each metering land passes Q = Kl * x * sqrt(dp) (turbulent orifice, x = opening 0..1).
// For an opening xv > 0 the valve connects supply -> chamber A and chamber B -> tank:
//     QA = Kl xv sqrt(Ps - pA),   QB = -Kl xv sqrt(pB - Pt)          (QA, QB: inflows)
// and for xv < 0 the other pair of lands: QA = -Kl |xv| sqrt(pA - Pt), QB = Kl |xv| sqrt(Ps - pB).
// Reduction to the load-flow formula: with Pt = 0 and the symmetric pressures of a symmetric
// cylinder, pA = (Ps + PL)/2, pB = (Ps - PL)/2, both lands see (Ps - sign(xv) PL)/2, so
//     QL = Kl xv sqrt((Ps - sign(xv) PL)/2) = Kq xv sqrt(Ps - sign(xv) PL),   Kq = Kl / sqrt(2).
// Sizing: rated flow Qr at the rated total drop dpr (both lands, no load) gives
//     Kq = Qr / sqrt(dpr),   Kl = Qr / sqrt(dpr / 2).
// sqrt(dp) is regularised below |dp| < dp_lam (a small laminar region) by the odd cubic
//     g(dp) = dp (5 - dp^2/dp_lam^2) / (4 sqrt(dp_lam)),
// which meets sign(dp) sqrt(|dp|) with equal value and slope at |dp| = dp_lam and is exact
// outside; its finite slope at dp = 0 keeps the pressure equations non-stiff when a chamber
// pressure reaches the supply or tank pressure. Flow reverses with dp (no check valves).
#pragma once

#include <cmath>

namespace shake::plant {

/// sign(dp) sqrt(|dp|), with the laminar cubic inside |dp| < dp_lam (dp_lam > 0).
inline double regularised_sqrt(double dp, double dp_lam) {
  const double a = std::abs(dp);
  if (a >= dp_lam) return dp >= 0 ? std::sqrt(a) : -std::sqrt(a);
  return dp * (5.0 - dp * dp / (dp_lam * dp_lam)) / (4.0 * std::sqrt(dp_lam));
}

struct ChamberFlows {
  double into_a = 0;  ///< m^3/s into chamber A
  double into_b = 0;  ///< m^3/s into chamber B
};

/// Flows of a critically-centred 4-way valve at opening `xv` (-1..1, already saturated).
inline ChamberFlows chamber_flows(double kl, double xv, double ps, double pt, double pa, double pb,
                                  double dp_lam) {
  ChamberFlows q;
  if (xv > 0) {
    q.into_a = kl * xv * regularised_sqrt(ps - pa, dp_lam);
    q.into_b = -kl * xv * regularised_sqrt(pb - pt, dp_lam);
  } else if (xv < 0) {
    q.into_a = kl * xv * regularised_sqrt(pa - pt, dp_lam);
    q.into_b = -kl * xv * regularised_sqrt(ps - pb, dp_lam);
  }
  return q;
}

}  // namespace shake::plant
