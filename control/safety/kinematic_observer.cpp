#include "control/safety/kinematic_observer.hpp"

#include <cmath>
#include <numbers>

namespace shake::control::safety {

void KinematicObserver::configure(double crossover_hz, double fs_hz) {
  dt_ = 1.0 / fs_hz;
  const double p = std::exp(-2.0 * std::numbers::pi * crossover_hz * dt_);
  k1_ = 1.0 - p * p;
  k2_ = (1.0 - p) * (1.0 - p);
  primed_ = false;
}

double KinematicObserver::update(double l_m, double a_mps2) noexcept {
  if (!primed_) {
    restart(l_m, 0.0, a_mps2);
    return e_;
  }
  x_ += v_ * dt_ + (2.0 * a_ + a_mps2) * dt_ * dt_ / 6.0;
  v_ += 0.5 * (a_ + a_mps2) * dt_;
  a_ = a_mps2;
  e_ = l_m - x_;
  x_ += k1_ * e_;
  v_ += k2_ * e_ / dt_;
  return e_;
}

}  // namespace shake::control::safety
