// Supply pressure: the pump / unloading valve follows a target with the configured ramp time.
//
//     Ps' = R e / sqrt(e^2 + (R tau)^2),   e = target - Ps,   R = Ps_nominal / ramp_time
// i.e. a rate-limited ramp at R (full pressure in `pressure_ramp_s`) that eases into the target
// over tau (a first-order approach with time constant tau once |e| << R tau).
#pragma once

#include <cmath>

namespace shake::plant {

struct SupplyParams {
  double ramp_rate_pa_per_s = 25e6;
  double settle_time_s = 0.02;  ///< tau
  double tank_pa = 0;           ///< return pressure Pt
};

inline double supply_derivative(const SupplyParams& p, double ps, double target) {
  const double e = target - ps;
  const double band = p.ramp_rate_pa_per_s * p.settle_time_s;
  return p.ramp_rate_pa_per_s * e / std::sqrt(e * e + band * band);
}

}  // namespace shake::plant
