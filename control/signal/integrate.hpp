// Time integration of uniformly sampled signals (trapezoidal rule), from rest:
//     v[0] = 0,  v[t] = v[t-1] + (a[t-1] + a[t]) dt / 2
#pragma once

#include <utility>

#include "control/signal/spectra.hpp"

namespace shake::control {

/// Cumulative trapezoidal integral of every column, starting at 0.
TimeSignals integrate(const TimeSignals& x, double dt_s);

/// Streams the single and double integral (velocity and displacement from rest) of every
/// column sample by sample, calling visit(t, v, d) with the rows at sample t; nothing of the
/// record's length is allocated. The same numbers as integrate(x) and integrate(integrate(x)).
template <class Visit>
void for_each_integral(const TimeSignals& a, double dt_s, Visit&& visit) {
  const Eigen::Index n = a.rows();
  if (n == 0) return;
  const double h = 0.5 * dt_s;
  Eigen::RowVectorXd v = Eigen::RowVectorXd::Zero(a.cols()), d = v, v_next = v;
  visit(Eigen::Index{0}, std::as_const(v), std::as_const(d));
  for (Eigen::Index t = 1; t < n; ++t) {
    v_next = v + h * (a.row(t - 1) + a.row(t));
    d += h * (v + v_next);
    v.swap(v_next);
    visit(t, std::as_const(v), std::as_const(d));
  }
}

}  // namespace shake::control
