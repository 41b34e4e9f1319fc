#include "control/metrics/response_spectrum.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shake::control::metrics {

SdofOscillator::SdofOscillator(double period_s, double damping, double dt_s) {
  if (!(period_s > 0.0) || !(damping >= 0.0 && damping < 1.0) || !(dt_s > 0.0)) {
    throw std::invalid_argument("SDOF oscillator: needs period > 0, damping in [0, 1), dt > 0");
  }
  const double w = 2.0 * std::numbers::pi / period_s;
  const double wd = w * std::sqrt(1.0 - damping * damping);
  const double e = std::exp(-damping * w * dt_s);
  const double s = std::sin(wd * dt_s);
  const double c = std::cos(wd * dt_s);
  omega_ = w;
  phi_ << e * (c + damping * w / wd * s), e * s / wd,  //
      -e * w * w / wd * s, e * (c - damping * w / wd * s);
  Eigen::Matrix2d f;
  f << 0.0, 1.0, -w * w, -2.0 * damping * w;
  const Eigen::Matrix2d f_inv = f.inverse();
  const Eigen::Vector2d g(0.0, -1.0);
  const Eigen::Matrix2d step = phi_ - Eigen::Matrix2d::Identity();
  const Eigen::Vector2d gamma0 = f_inv * step * g;
  const Eigen::Vector2d gamma1 = (f_inv * f_inv * step / dt_s - f_inv) * g;
  gamma_i_ = gamma0 - gamma1;
  gamma_next_ = gamma1;
}

void SdofOscillator::displacement(const Eigen::Ref<const Eigen::VectorXd>& a,
                                  Eigen::VectorXd& x) const {
  x.resize(a.size());
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  if (a.size() == 0) return;
  x[0] = 0.0;
  for (Eigen::Index i = 0; i + 1 < a.size(); ++i) {
    z = phi_ * z + gamma_i_ * a[i] + gamma_next_ * a[i + 1];
    x[i + 1] = z[0];
  }
}

double SdofOscillator::peak_displacement(const Eigen::Ref<const Eigen::VectorXd>& a) const {
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  double peak = 0.0;
  for (Eigen::Index i = 0; i + 1 < a.size(); ++i) {
    z = phi_ * z + gamma_i_ * a[i] + gamma_next_ * a[i + 1];
    peak = std::max(peak, std::abs(z[0]));
  }
  return peak;
}

Eigen::VectorXd log_periods(double t_min_s, double t_max_s, int count) {
  if (!(t_min_s > 0.0) || !(t_max_s > t_min_s) || count < 2) {
    throw std::invalid_argument("log_periods: needs 0 < t_min < t_max and at least 2 periods");
  }
  Eigen::VectorXd t(count);
  const double ratio = std::log(t_max_s / t_min_s) / static_cast<double>(count - 1);
  for (int i = 0; i < count; ++i) t[i] = t_min_s * std::exp(ratio * static_cast<double>(i));
  return t;
}

Eigen::VectorXd pseudo_acceleration_spectrum(const Eigen::Ref<const Eigen::VectorXd>& accel,
                                             double fs_hz, const Eigen::VectorXd& periods_s,
                                             double damping) {
  if (!(fs_hz > 0.0)) throw std::invalid_argument("response spectrum: fs must be positive");
  // The recurrence is serial in time but independent across periods: a block of periods steps
  // together through the record, so that their chains overlap instead of each one waiting on
  // its own latency, and the block's state stays in registers.
  constexpr Eigen::Index kBlock = 8;
  const double dt = 1.0 / fs_hz;
  const Eigen::Index samples = accel.size();
  Eigen::VectorXd psa(periods_s.size());
  for (Eigen::Index first = 0; first < periods_s.size(); first += kBlock) {
    const Eigen::Index count = std::min(kBlock, periods_s.size() - first);
    // Unused lanes step an oscillator of zero coefficients: it stays at rest.
    double p00[kBlock] = {}, p01[kBlock] = {}, p10[kBlock] = {}, p11[kBlock] = {};
    double gi0[kBlock] = {}, gi1[kBlock] = {}, gn0[kBlock] = {}, gn1[kBlock] = {};
    double x[kBlock] = {}, v[kBlock] = {}, peak[kBlock] = {};
    for (Eigen::Index k = 0; k < count; ++k) {
      const SdofOscillator osc(periods_s[first + k], damping, dt);
      p00[k] = osc.phi()(0, 0), p01[k] = osc.phi()(0, 1);
      p10[k] = osc.phi()(1, 0), p11[k] = osc.phi()(1, 1);
      gi0[k] = osc.gamma_i()[0], gi1[k] = osc.gamma_i()[1];
      gn0[k] = osc.gamma_next()[0], gn1[k] = osc.gamma_next()[1];
    }
    for (Eigen::Index i = 0; i + 1 < samples; ++i) {
      const double a0 = accel[i];
      const double a1 = accel[i + 1];
      for (Eigen::Index k = 0; k < kBlock; ++k) {
        const double next_x = p00[k] * x[k] + p01[k] * v[k] + gi0[k] * a0 + gn0[k] * a1;
        v[k] = p10[k] * x[k] + p11[k] * v[k] + gi1[k] * a0 + gn1[k] * a1;
        x[k] = next_x;
        peak[k] = std::max(peak[k], std::abs(next_x));
      }
    }
    for (Eigen::Index k = 0; k < count; ++k) {
      const double w = 2.0 * std::numbers::pi / periods_s[first + k];
      psa[first + k] = w * w * peak[k];
    }
  }
  return psa;
}

double share_outside(const Eigen::VectorXd& target_psa, const Eigen::VectorXd& achieved_psa,
                     double band) {
  if (target_psa.size() == 0 || target_psa.size() != achieved_psa.size()) {
    throw std::invalid_argument("share_outside: spectra of " + std::to_string(target_psa.size()) +
                                " and " + std::to_string(achieved_psa.size()) + " periods");
  }
  Eigen::Index outside = 0;
  for (Eigen::Index p = 0; p < target_psa.size(); ++p) {
    const double t = target_psa[p];
    const double a = achieved_psa[p];
    // |a / t - 1| > band, written without dividing by a target that may be zero.
    if (std::abs(a - t) > band * std::abs(t)) ++outside;
  }
  return static_cast<double>(outside) / static_cast<double>(target_psa.size());
}

}  // namespace shake::control::metrics
