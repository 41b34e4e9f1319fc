#include "control/safety/parity_check.hpp"

#include <cmath>

namespace shake::control::safety {

void ParityCheck::configure(const servo::TableKinematics& k, double alpha) {
  m_ = k.actuators;
  n_ = k.internal;
  diag_ = n_.diagonal();
  r_ = servo::ActuatorVector::Zero(m_);
  alpha_ = alpha;
  primed_ = false;
}

void ParityCheck::update(const double* readings) noexcept {
  const Eigen::Map<const servo::ActuatorVector> l(readings, m_);
  if (!primed_) {
    r_.noalias() = n_ * l;
    primed_ = true;
    return;
  }
  r_ *= alpha_;
  r_.noalias() += (1.0 - alpha_) * (n_ * l);
}

ParityCheck::Explanation ParityCheck::explain() const noexcept {
  Explanation e;
  double best = 0;
  for (int i = 0; i < m_; ++i) {
    if (!redundant(i)) continue;
    const double fit = std::abs(r_(i)) / std::sqrt(diag_(i));
    if (fit > best) {
      best = fit;
      e.sensor = i;
    }
  }
  if (e.sensor < 0) return e;
  e.error = r_(e.sensor) / diag_(e.sensor);
  for (int i = 0; i < m_; ++i) {
    if (redundant(i) && std::abs(r_(i)) / std::sqrt(diag_(i)) >= kSameFit * best) {
      e.candidates |= 1u << static_cast<unsigned>(i);
    }
  }
  return e;
}

}  // namespace shake::control::safety
