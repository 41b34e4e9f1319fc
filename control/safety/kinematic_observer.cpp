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
    x_ = l_m;
    v_ = 0;
    e_ = 0;
    primed_ = true;
    return e_;
  }
  x_ += v_ * dt_ + 0.5 * a_mps2 * dt_ * dt_;
  v_ += a_mps2 * dt_;
  e_ = l_m - x_;
  x_ += k1_ * e_;
  v_ += k2_ * e_ / dt_;
  return e_;
}

}  // namespace shake::control::safety
