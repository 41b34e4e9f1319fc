// Servo-valve spool: a second-order system with saturation.
//
//     xv'' = wv^2 (sat(u) - xv) - 2 zeta wv xv'        (xv, u normalised: 1 = full opening)
//
// sat(u) clamps the command to -1..1 (servo-amplifier saturation); the metering opening is
// sat(xv), so the spool's small overshoot past its stops does not add flow. A stuck spool
// (fault) keeps its position: xv' = xv'' = 0.
#pragma once

#include <algorithm>

#include "config/rig_config.hpp"

namespace shake::plant {

struct ValveParams {
  double omega_rps = 0;      ///< natural frequency wv, rad/s
  double zeta = 0;           ///< damping ratio
  double land_coeff = 0;     ///< Kl of one metering land, m^3/s/sqrt(Pa)
  double laminar_dp_pa = 0;  ///< width of the laminar region of the orifice law

  static ValveParams from_config(const config::ValveConfig& v);
  /// Load-flow gain Kq = Kl / sqrt(2) of Q = Kq xv sqrt(Ps - sign(xv) PL).
  [[nodiscard]] double load_flow_gain() const;
};

struct ValveState {
  double position = 0;  ///< xv, normalised
  double rate = 0;      ///< xv', 1/s
};

struct ValveRates {
  double position = 0;
  double rate = 0;
};

inline double saturate_unit(double u) {
  return std::clamp(u, -1.0, 1.0);
}

inline ValveRates valve_derivative(const ValveParams& p, const ValveState& s, double command,
                                   bool stuck) {
  if (stuck) return {};
  const double w = p.omega_rps;
  return {s.rate, w * w * (saturate_unit(command) - s.position) - 2.0 * p.zeta * w * s.rate};
}

}  // namespace shake::plant
