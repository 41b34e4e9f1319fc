#include "plant_sim/valve_model.hpp"

#include <cmath>
#include <numbers>

namespace shake::plant {

namespace {
// 0.2 MPa: far below any operating drop (the sqrt law is exact above it), wide enough that the
// orifice slope at zero drop, beta / V * Kl * 1.25 / sqrt(dp_lam) <= 7000 1/s even with the
// smallest chamber, stays inside RK4's stability limit (|lambda h| < 2.78) down to 3 substeps.
constexpr double kLaminarDropPa = 2.0e5;
}  // namespace

ValveParams ValveParams::from_config(const config::ValveConfig& v) {
  ValveParams p;
  p.omega_rps = 2.0 * std::numbers::pi * v.natural_frequency_hz;
  p.zeta = v.damping_ratio;
  const double rated_flow_m3ps = v.rated_flow_lpm / 60000.0;
  p.land_coeff = rated_flow_m3ps / std::sqrt(v.rated_pressure_drop_pa / 2.0);
  p.laminar_dp_pa = kLaminarDropPa;
  return p;
}

double ValveParams::load_flow_gain() const {
  return land_coeff / std::numbers::sqrt2;
}

}  // namespace shake::plant
