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
// pL rises and their flow falls as it says). RT-safe after configure.
#pragma once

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

  static FlowConstants from_config(const config::RigConfig& rig, double stroke_m);
};

class FlowCheck {
 public:
  void configure(const FlowConstants& c, double filter_alpha);
  /// One tick: `u_applied` the command held since the last tick, `p_load` and `ps` measured
  /// now, `v` the actuator's measured velocity now. Returns the filtered residual (m/s).
  /// \note RT-safe.
  double update(double u_applied, double p_load, double ps, double v) noexcept;
  [[nodiscard]] double residual() const noexcept { return residual_.y; }
  /// The velocity the command should give, low-passed as the residual is.
  [[nodiscard]] double expected() const noexcept { return expected_.y; }
  [[nodiscard]] double spool() const noexcept { return xv_; }
  void reset() noexcept;

 private:
  FlowConstants c_;
  double xv_ = 0, xv_rate_ = 0;
  double previous_p_ = 0;
  bool primed_ = false;
  LowPass residual_;
  LowPass expected_;
};

}  // namespace shake::control::safety
