// Time integration of uniformly sampled signals (trapezoidal rule), from rest:
//     v[0] = 0,  v[t] = v[t-1] + (a[t-1] + a[t]) dt / 2
#pragma once

#include "control/signal/spectra.hpp"

namespace shake::control {

/// Cumulative trapezoidal integral of every column, starting at 0.
TimeSignals integrate(const TimeSignals& x, double dt_s);

}  // namespace shake::control
