// One actuator's velocity against the flow its valve command should give (stuck valve test).
//
// The spool follows the command through the valve's second-order dynamics (120 Hz, zeta 0.7 on
// the shipped rigs), modelled here exactly (zero-order hold over the tick, as the DAC holds
// it). The load flow of the critically-centred valve (plant_sim/orifice.hpp) and the piston's
// continuity give the velocity the command should produce:
//     A v = Kq xv sqrt(Ps - Pt - sign(xv) pL) - Cl pL - Vt / (4 beta) dpL/dt
// with pL the measured differential pressure, Vt = both chambers and hoses (constant over the
// stroke), Kq = Qrated / sqrt(dp_rated). The residual is the measured actuator velocity minus
// that, low-passed (flow_filter_hz). A stuck spool keeps its opening while the servo moves the
// command away: the residual grows with the difference, on that actuator only; the healthy
// actuators of the table, pushed into a force fight by it, still obey the orifice law (their
// pL rises and their flow falls as it says).
//
// On small motion (identification noise, 0.05 g) that residual is a few mm/s, inside the
// absolute floor the model's error on strong motion needs. There the test is the valve's
// response to its own command: with f the modelled spool's flow velocity, a stuck spool gives
// r = f_stuck - f (its flow no longer moves with f: the regression slope of r on f over a short
// window is -1), a healthy one r = e f + noise (slope e, the flow gain's error, near 0). The
// slope is judged only where f has moved enough for it to mean anything. RT-safe after
// configure.
#pragma once

#include <cmath>

#include "config/rig_config.hpp"
#include "control/safety/filters.hpp"

namespace shake::control::safety {

struct FlowConstants {
  double kq = 0;          ///< load-flow gain, m^3/s/sqrt(Pa)
  double area = 0;        ///< m^2
  double leakage = 0;     ///< m^3/s/Pa
  double compliance = 0;  ///< Vt / (4 beta), m^3/Pa
  double tank_pa = 0;
  double fs = 1000;  ///< servo rate, Hz
  // spool: s(k+1) = phi s(k) + gamma u(k), s = [xv, xv']
  double phi[2][2] = {{1, 0}, {0, 1}};
  double gamma[2] = {0, 0};
  // the same spool at the slowest bandwidth the test allows (valve_bandwidth_tolerance)
  double phi_slow[2][2] = {{1, 0}, {0, 1}};
  double gamma_slow[2] = {0, 0};

  static FlowConstants from_config(const config::RigConfig& rig, double stroke_m);
};

class FlowCheck {
 public:
  /// `filter_alpha` the residual's low-pass pole, `window_alpha` that of the response window.
  void configure(const FlowConstants& c, double filter_alpha, double window_alpha);
  /// One tick: `u_applied` the command held since the last tick, `p_load` and `ps` measured
  /// now, `v` the actuator's measured velocity now. Returns the filtered residual (m/s).
  /// \note RT-safe.
  double update(double u_applied, double p_load, double ps, double v) noexcept;
  [[nodiscard]] double residual() const noexcept { return residual_.y; }
  /// The velocity the command should give, low-passed as the residual is.
  [[nodiscard]] double expected() const noexcept { return expected_.y; }
  /// How far that velocity would be off were the valve as slow as the tolerance allows
  /// (|modelled - slow|, low-passed as the residual is): the model's own error bound.
  [[nodiscard]] double bandwidth_spread() const noexcept { return std::abs(spread_.y); }
  [[nodiscard]] double spool() const noexcept { return xv_; }
  /// Regression slope of the residual on the modelled flow velocity over the window: -1 when
  /// the spool is stuck, near 0 when the valve follows its command.
  [[nodiscard]] double response_slope() const noexcept;
  /// How much the modelled flow velocity moved over the window (its standard deviation, m/s).
  [[nodiscard]] double response_excitation() const noexcept;
  void reset() noexcept;

 private:
  FlowConstants c_;
  double xv_ = 0, xv_rate_ = 0;
  double slow_xv_ = 0, slow_rate_ = 0;  ///< the slowest healthy spool's state
  double previous_p_ = 0;
  bool primed_ = false;
  LowPass residual_;
  LowPass expected_;
  LowPass spread_;
  LowPass flow_;  ///< the modelled spool's flow velocity, filtered as the residual is
  /// Exponentially weighted means and (co)variances of the filtered flow f and residual r.
  double window_alpha_ = 0;
  double mean_f_ = 0, mean_r_ = 0, var_f_ = 0, cov_rf_ = 0;
  bool window_primed_ = false;
};

}  // namespace shake::control::safety
