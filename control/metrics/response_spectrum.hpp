// Pseudo-acceleration response spectrum by the exact piecewise-linear recurrence
// (Nigam & Jennings 1969).
//
// A damped single-degree-of-freedom oscillator on the moving base, relative displacement x:
//
//   x'' + 2 zeta w x' + w^2 x = -a(t),      w = 2 pi / T,   PSA(T) = w^2 max |x(t)|
//
// With the state z = [x, x'], z' = F z + G a, F = [[0, 1], [-w^2, -2 zeta w]], G = [0, -1]^T,
// and a(t) linear between samples, one step of dt is exact:
//
//   z_i+1 = Phi z_i + Gamma0 a_i + Gamma1 (a_i+1 - a_i)
//   Phi    = exp(F dt)
//          = e^(-zeta w dt) [[cos + zeta w / wd sin, sin / wd], [-w^2 / wd sin, cos - zeta w / wd
//          sin]]
//   Gamma0 = F^-1 (Phi - I) G,   Gamma1 = (F^-2 (Phi - I) / dt - F^-1) G,   wd = w sqrt(1 - zeta^2)
//
// so the only error is the linear interpolation of the record itself (no Euler drift).
#pragma once

#include <Eigen/Core>

namespace shake::control::metrics {

class SdofOscillator {
 public:
  /// period_s > 0, damping in [0, 1), dt_s > 0; throws std::invalid_argument otherwise.
  SdofOscillator(double period_s, double damping, double dt_s);

  /// Relative displacement x_i for the base acceleration a_i, starting at rest.
  void displacement(const Eigen::Ref<const Eigen::VectorXd>& base_accel, Eigen::VectorXd& x) const;
  /// max_i |x_i| for the base acceleration, starting at rest.
  [[nodiscard]] double peak_displacement(const Eigen::Ref<const Eigen::VectorXd>& base_accel) const;
  [[nodiscard]] double omega() const { return omega_; }
  [[nodiscard]] const Eigen::Matrix2d& phi() const { return phi_; }
  [[nodiscard]] const Eigen::Vector2d& gamma_i() const { return gamma_i_; }
  [[nodiscard]] const Eigen::Vector2d& gamma_next() const { return gamma_next_; }

 private:
  double omega_ = 0.0;
  Eigen::Matrix2d phi_;
  Eigen::Vector2d gamma_i_;     ///< Gamma0 - Gamma1, multiplies a_i
  Eigen::Vector2d gamma_next_;  ///< Gamma1, multiplies a_i+1
};

/// count periods spaced logarithmically from t_min_s to t_max_s (both included).
Eigen::VectorXd log_periods(double t_min_s = 0.05, double t_max_s = 5.0, int count = 100);

/// PSA(T) = w^2 max|x| per period, in the unit of accel (g in, g out). Every period's
/// oscillator in one pass over the record (vectorised over periods); each one steps exactly as
/// SdofOscillator::peak_displacement does.
Eigen::VectorXd pseudo_acceleration_spectrum(const Eigen::Ref<const Eigen::VectorXd>& accel,
                                             double fs_hz, const Eigen::VectorXd& periods_s,
                                             double damping = 0.05);

/// Share of periods (0..1) where achieved / target lies outside 1 +- band.
double share_outside(const Eigen::VectorXd& target_psa, const Eigen::VectorXd& achieved_psa,
                     double band = 0.10);

}  // namespace shake::control::metrics
