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
// Displacement drift: even with both ends at rest, a record's displacement from rest can
// wander far (a velocity offset left by the tapers, energy at the foot of the high-pass edge).
// The slow part of d is fitted by least squares with the clamped basis
//     b_k(t) = tau^3 (1 - tau)^3 L_k(2 tau - 1),  tau = t / T,  k < kDriftTerms (Legendre L_k)
// and P = sum c_k b_k is removed: a -= P''. Since b_k, b_k' and b_k'' vanish at both ends, the
// record still starts and ends at rest; P spans periods >= T / kDriftTerms, below the band of
// a record a few times longer than 1 / f_lo.
#pragma once

#include "control/signal/spectra.hpp"

namespace shake::control {

void detrend(TimeSignals& a);

inline constexpr int kDriftTerms = 8;

void baseline_correct(TimeSignals& a, double dt_s);

}  // namespace shake::control
