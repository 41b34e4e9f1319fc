#include "control/safety/flow_check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "config/hydraulic_constants.hpp"
namespace shake::control::safety {

namespace {
/// The spool's state after one tick from `s` under a held command `u` (RK4, fine steps).
void spool_step(double w, double zeta, double dt, double u, double s[2]) {
  const auto f = [&](const double x[2], double d[2]) {
    d[0] = x[1];
    d[1] = w * w * (u - x[0]) - 2.0 * zeta * w * x[1];
  };
  constexpr int kSteps = 64;
  const double h = dt / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    double k1[2], k2[2], k3[2], k4[2], t[2];
    f(s, k1);
    for (int j = 0; j < 2; ++j) t[j] = s[j] + 0.5 * h * k1[j];
    f(t, k2);
    for (int j = 0; j < 2; ++j) t[j] = s[j] + 0.5 * h * k2[j];
    f(t, k3);
    for (int j = 0; j < 2; ++j) t[j] = s[j] + h * k3[j];
    f(t, k4);
    for (int j = 0; j < 2; ++j) s[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
}
}  // namespace

FlowConstants FlowConstants::from_config(const config::RigConfig& rig, double stroke_m) {
  const auto& a = rig.actuator;
  FlowConstants c;
  c.kq = config::valve_flow_gain(a.valve);
  c.area = a.area_m2;
  c.leakage = a.leakage_m3ps_per_pa;
  c.compliance =
      config::mid_stroke_chamber_m3(a, stroke_m) / (2.0 * rig.hydraulics.bulk_modulus_pa);
  c.tank_pa = rig.hydraulics.return_pressure_pa;
  c.fs = rig.fs_hz;
  const double w = 2.0 * std::numbers::pi * a.valve.natural_frequency_hz;
  const double dt = 1.0 / rig.fs_hz;
  // Zero-order-hold discretisation: the responses to each initial state and to a unit command.
  const auto discretise = [&](double wn, double to_phi[2][2], double to_gamma[2]) {
    for (int j = 0; j < 2; ++j) {
      double s[2] = {j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0};
      spool_step(wn, a.valve.damping_ratio, dt, 0.0, s);
      to_phi[0][j] = s[0];
      to_phi[1][j] = s[1];
    }
    double s[2] = {0, 0};
    spool_step(wn, a.valve.damping_ratio, dt, 1.0, s);
    to_gamma[0] = s[0];
    to_gamma[1] = s[1];
  };
  discretise(w, c.phi, c.gamma);
  discretise(w * (1.0 - rig.safety.plausibility.valve_bandwidth_tolerance), c.phi_slow,
             c.gamma_slow);
  return c;
}

void FlowCheck::configure(const FlowConstants& c, double filter_alpha, double window_alpha) {
  c_ = c;
  residual_.alpha = expected_.alpha = flow_.alpha = spread_.alpha = filter_alpha;
  window_alpha_ = window_alpha;
  reset();
}

void FlowCheck::reset() noexcept {
  xv_ = xv_rate_ = 0;
  slow_xv_ = slow_rate_ = 0;
  spread_.reset();
  primed_ = false;
  residual_.reset();
  expected_.reset();
  flow_.reset();
  mean_f_ = mean_r_ = var_f_ = cov_rf_ = 0;
  window_primed_ = false;
}

double FlowCheck::response_slope() const noexcept {
  return var_f_ > 0 ? cov_rf_ / var_f_ : 0.0;
}

double FlowCheck::response_excitation() const noexcept {
  return std::sqrt(var_f_);
}

double FlowCheck::update(double u_applied, double p_load, double ps, double v) noexcept {
  const double u = std::clamp(u_applied, -1.0, 1.0);  // the servo amplifier saturates
  const double x = c_.phi[0][0] * xv_ + c_.phi[0][1] * xv_rate_ + c_.gamma[0] * u;
  xv_rate_ = c_.phi[1][0] * xv_ + c_.phi[1][1] * xv_rate_ + c_.gamma[1] * u;
  xv_ = x;
  const double xs =
      c_.phi_slow[0][0] * slow_xv_ + c_.phi_slow[0][1] * slow_rate_ + c_.gamma_slow[0] * u;
  slow_rate_ = c_.phi_slow[1][0] * slow_xv_ + c_.phi_slow[1][1] * slow_rate_ + c_.gamma_slow[1] * u;
  slow_xv_ = xs;
  const double dp_dt = primed_ ? (p_load - previous_p_) * c_.fs : 0.0;
  previous_p_ = p_load;
  primed_ = true;
  const auto orifice = [&](double spool) {
    const double opening = std::clamp(spool, -1.0, 1.0);
    const double drop = std::max(0.0, ps - c_.tank_pa - std::copysign(1.0, opening) * p_load);
    return c_.kq * opening * std::sqrt(drop);
  };
  const double flow = orifice(xv_);
  spread_.step((flow - orifice(slow_xv_)) / c_.area);
  const double expected = (flow - c_.leakage * p_load - c_.compliance * dp_dt) / c_.area;
  expected_.step(expected);
  const double f = flow_.step(flow / c_.area);
  const double r = residual_.step(v - expected);
  if (!window_primed_) {
    mean_f_ = f;
    mean_r_ = r;
    window_primed_ = true;
  }
  const double w = 1.0 - window_alpha_;
  mean_f_ += w * (f - mean_f_);
  mean_r_ += w * (r - mean_r_);
  const double df = f - mean_f_, dr = r - mean_r_;
  var_f_ = window_alpha_ * var_f_ + w * df * df;
  cov_rf_ = window_alpha_ * cov_rf_ + w * df * dr;
  return r;
}

}  // namespace shake::control::safety
