// Mean/trend removal and baseline correction of acceleration records.
//
// detrend: subtracts the least-squares line a0 + a1 t from each channel.
// baseline correction: a record whose velocity or displacement does not return to zero
// would leave the table moving or off-centre. With v, d its integrals from rest, a correction
//     a_c(t) = c0 phi0(t) + c1 phi1(t),  phi0 = sin^2(pi t / T),  phi1 = phi0 (t / T - 1/2)
// is subtracted, with c0, c1 solving v(T) = 0 and d(T) = 0 (a 2 x 2 system on the integrals of
// the phis). The phis vanish at both ends (the record still starts and ends at rest) and
// have a period of the record length: far below any control band, so the in-band content is
// untouched.
#pragma once

#include "control/signal/spectra.hpp"

namespace shake::control {

void detrend(TimeSignals& a);

void baseline_correct(TimeSignals& a, double dt_s);

}  // namespace shake::control
