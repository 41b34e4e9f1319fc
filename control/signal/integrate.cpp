#include "control/signal/integrate.hpp"

namespace shake::control {

TimeSignals integrate(const TimeSignals& x, double dt_s) {
  TimeSignals y(x.rows(), x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    double sum = 0.0;
    if (x.rows() > 0) y(0, c) = 0.0;
    for (Eigen::Index t = 1; t < x.rows(); ++t) {
      sum += 0.5 * (x(t - 1, c) + x(t, c)) * dt_s;
      y(t, c) = sum;
    }
  }
  return y;
}

}  // namespace shake::control
