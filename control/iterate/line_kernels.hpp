// Per-line kernels of the spectral iteration, one pass over the lines each.
//
// Internal to spectral_iteration.cpp. Templated on the channel count so that the common rig
// sizes (1..6 channels) run on fixed-size Eigen types (unrolled, vectorised, no temporaries on
// the heap); other counts use bounded dynamic types (at most kMaxChannels, still on the stack).
// Each kernel touches a line's impedance block once, while it sits in L1.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

#include "control/iterate/iteration_state.hpp"
#include "control/iterate/spectral_iteration.hpp"

namespace shake::control::iterate::detail {

template <int N>
using Vec = Eigen::Matrix<cplx, N, 1, Eigen::ColMajor, (N == Eigen::Dynamic ? kMaxChannels : N), 1>;
template <int N>
using ColMap = Eigen::Map<Eigen::Matrix<cplx, N, 1>>;
template <int N>
using ConstColMap = Eigen::Map<const Eigen::Matrix<cplx, N, 1>>;
template <int N>
using MatMap = Eigen::Map<Eigen::Matrix<cplx, N, N>>;

struct StepSettings {
  double scale = 1.0;       ///< the played drive was scale * planned
  double gain = 0.5;        ///< alpha of the next step
  double tolerance = 1e-5;  ///< freeze threshold on ||E|| / ||R||
  double max_alpha = 2.0;
  double min_cos = 1e-6;
  double noise_factor = 3.0;  ///< differences of two runs are noise below factor sqrt(2) ||N||
  bool broyden = true;        ///< adaptive: update J from the control-run secant pair
};

/// Calls f(std::integral_constant<int, N>) with N = n for 1..6, else Eigen::Dynamic.
template <class F>
void dispatch_channels(Eigen::Index n, F&& f) {
  switch (n) {
    case 1:
      f(std::integral_constant<int, 1>{});
      break;
    case 2:
      f(std::integral_constant<int, 2>{});
      break;
    case 3:
      f(std::integral_constant<int, 3>{});
      break;
    case 4:
      f(std::integral_constant<int, 4>{});
      break;
    case 5:
      f(std::integral_constant<int, 5>{});
      break;
    case 6:
      f(std::integral_constant<int, 6>{});
      break;
    default:
      f(std::integral_constant<int, Eigen::Dynamic>{});
      break;
  }
}

template <int N>
ColMap<N> col(Spectra& x, Eigen::Index l) {
  return ColMap<N>(x.col(l).data(), x.rows());
}
template <int N>
ConstColMap<N> col(const Spectra& x, Eigen::Index l) {
  return ConstColMap<N>(x.col(l).data(), x.rows());
}
template <int N>
MatMap<N> block(LineMatrices& j, Eigen::Index l) {
  const Eigen::Index n = j.rows();
  return MatMap<N>(j.data().data() + l * n * n, n, n);
}

/// a * b in registers. A complex scalar that Eigen broadcasts is first stored as two halves and
/// reloaded whole, a store-forwarding stall per use; per-element products avoid it.
inline cplx mul(cplx a, cplx b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

/// Eq. 61 with its safeguards; J is left unchanged unless the outcome is Updated.
template <int N>
using RowVec =
    Eigen::Matrix<cplx, 1, N, Eigen::RowMajor, 1, (N == Eigen::Dynamic ? kMaxChannels : N)>;

/// Scratch vectors of one pass, made once per pass: constructing a fixed-size vector of
/// std::complex zero-fills it, which costs as much as the arithmetic of a line.
template <int N>
struct Scratch {
  explicit Scratch(Eigen::Index n) : a(n), b(n), c(n), d(n), e(n), f(n), row(n) {}
  Vec<N> a, b, c, d, e, f;
  RowVec<N> row;
};

template <int N>
BroydenOutcome broyden_update(MatMap<N>& J, const Vec<N>& s, const Vec<N>& y, double y_noise,
                              double min_cos, Vec<N>& jy, RowVec<N>& sj, Vec<N>& u) {
  if (!(y.squaredNorm() > y_noise * y_noise)) return BroydenOutcome::SkippedNoise;
  jy.noalias() = J * y;
  const cplx den = s.dot(jy);  // s^H J y
  // |den| > min_cos ||s|| ||J y||, squared: std::abs of a complex is a slow hypot.
  const double size2 = s.squaredNorm() * jy.squaredNorm();
  if (!(size2 > 0.0) || !(std::norm(den) > min_cos * min_cos * size2)) {
    return BroydenOutcome::SkippedDegenerate;
  }
  sj.noalias() = s.adjoint() * J;
  // One reciprocal instead of n complex divisions (each a slow __divdc3 call).
  const cplx inv_den = std::conj(den) / std::norm(den);
  for (Eigen::Index i = 0; i < s.size(); ++i) u[i] = mul(s[i] - jy[i], inv_den);
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    const cplx c = sj[j];
    for (Eigen::Index i = 0; i < s.size(); ++i) J(i, j) += mul(u[i], c);
  }
  return BroydenOutcome::Updated;
}

/// After a control run: Broyden (adaptive), freeze test, and the next drive
/// planned = D + gain J E (the learning drive of the adaptive method, the next traditional drive).
template <int N>
void after_control_run(IterationState& st, const Spectra& c_new, const LineScales& scales,
                       const StepSettings& set) {
  const double tol2 = set.tolerance * set.tolerance;
  Scratch<N> w(st.channels());
  Vec<N>& dn = w.a;
  Vec<N>& s = w.b;
  Vec<N>& y = w.c;
  Vec<N>& e = w.d;
  Vec<N>& jv = w.e;  // J y, then J e
  Vec<N>& u = w.f;
  for (Eigen::Index l = 0; l < st.lines(); ++l) {
    auto P = col<N>(st.planned, l);
    auto D = col<N>(st.drive, l);
    auto C = col<N>(st.response, l);
    const auto R = col<N>(static_cast<const Spectra&>(st.reference), l);
    const auto Cn = col<N>(c_new, l);
    auto J = block<N>(st.impedance, l);
    dn = set.scale * P;
    const bool live = st.active[l] != 0 && st.frozen[l] == 0;
    BroydenOutcome outcome = BroydenOutcome::None;
    if (live && set.broyden && st.has_response) {
      s = dn - D;
      y = Cn - C;
      const double y_noise = set.noise_factor * std::sqrt(2.0) * scales.noise_norm[l];
      outcome = broyden_update<N>(J, s, y, y_noise, set.min_cos, jv, w.row, u);
    }
    st.broyden[l] = outcome;
    e = R - Cn;
    if (live && e.squaredNorm() < tol2 * scales.reference_norm[l] * scales.reference_norm[l]) {
      st.frozen[l] = 1;
    }
    D = dn;
    C = Cn;
    if (st.active[l] != 0 && st.frozen[l] == 0) {
      jv.noalias() = J * e;
      P = dn + set.gain * jv;
    } else {
      P = dn;
    }
  }
}

/// After a learning run: alpha_k (Eq. 68 with safeguards) and the control drive
/// planned = D + (alpha_k / alpha)(Dh - D).
template <int N>
void after_learning_run(IterationState& st, const Spectra& c_learn, const LineScales& scales,
                        const StepSettings& set) {
  Scratch<N> w(st.channels());
  Vec<N>& sh = w.a;
  Vec<N>& dc = w.b;
  Vec<N>& e = w.c;
  for (Eigen::Index l = 0; l < st.lines(); ++l) {
    auto P = col<N>(st.planned, l);
    const auto D = col<N>(static_cast<const Spectra&>(st.drive), l);
    if (st.active[l] == 0 || st.frozen[l] != 0) {
      P = D;
      st.gain_source[l] = GainSource::None;
      continue;
    }
    const auto C = col<N>(static_cast<const Spectra&>(st.response), l);
    const auto R = col<N>(static_cast<const Spectra&>(st.reference), l);
    const auto Ch = col<N>(c_learn, l);
    sh = set.scale * P - D;
    dc = Ch - C;
    e = R - C;
    const double dd = dc.squaredNorm();
    const double dc_noise = set.noise_factor * std::sqrt(2.0) * scales.noise_norm[l];
    cplx ak = set.gain;
    GainSource source = GainSource::NoiseFallback;
    if (dd > dc_noise * dc_noise && dd > 0.0) {
      ak = set.gain * dc.dot(e) / dd;  // alpha (dC^H E) / (dC^H dC)
      source = GainSource::Measured;
      const double mag2 = std::norm(ak);
      if (mag2 > set.max_alpha * set.max_alpha) {
        ak *= set.max_alpha / std::sqrt(mag2);
        source = GainSource::Clamped;
      }
    }
    st.alpha[l] = ak;
    st.gain_source[l] = source;
    const cplx step = ak / set.gain;
    for (Eigen::Index i = 0; i < sh.size(); ++i) P[i] = D[i] + mul(step, sh[i]);
  }
}

}  // namespace shake::control::iterate::detail
