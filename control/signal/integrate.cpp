#include "control/signal/integrate.hpp"

namespace shake::control {

TimeSignals integrate(const TimeSignals& x, double dt_s) {
  TimeSignals y(x.rows(), x.cols());
  if (x.rows() == 0) return y;
  // Row by row: the channels' running sums are independent chains the CPU overlaps, where a
  // column at a time waits on one add per sample.
  const double h = 0.5 * dt_s;
  y.row(0).setZero();
  for (Eigen::Index t = 1; t < x.rows(); ++t)
    y.row(t) = y.row(t - 1) + h * (x.row(t - 1) + x.row(t));
  return y;
}

}  // namespace shake::control
