// The secant method's pass over the lines after each control run (internal to
// spectral_iteration.cpp). Every run is a control run; there are no learning runs.
//
// On every line the drive is D = J0 U (J0 the FRF's regularised inverse), so U is the response
// the FRF predicts. Two consecutive control runs give the secant pair u = U_k - U_k-1,
// y = C_k - C_k-1, and y = G u with G = H J0 the model error (I for an exact FRF). The
// paper's alpha_k fits a complex scalar to one line's pair; at a long record's line spacing a
// line's pair is mostly noise (docs/iteration.md, "The adaptive method on long records").
// Here one n x n G is fitted per band of neighbouring lines, to every pair of every run so far,
// by ridge regression towards a prior c0 I (c0 = 1, the FRF, or the gain D0's run showed:
// below):
//
//   G_b = (sum y u^H + lambda c0 I)(sum u u^H + lambda I)^-1
//
// lambda = max(sigma_N^2, sigma^2 / tau^2): sigma_N^2 the noise variance of one component of
// a run difference (2 mean ||N||^2 / n, the ridge of a prior of unit variance), sigma^2 the
// variance of one component of y that the fit leaves unexplained (this run's pairs against
// the band's G, then refitted with it: on the rig mostly the distortion that moves with the
// drive on lines the step did not aim at), tau^2 = kSecantPriorVariance, the prior's
// variance per entry of G - c0 I. The next drive inverts G:
//
//   U_k+1 = U_k + g W_b E_k,  W_b = (G^H G + mu I)^-1 G^H,  D_k+1 = J0 U_k+1
//
// (mu: a ridge of 1e-9 of G's mean squared singular value), and
// g = g0 (1 - ||N||^2 / ||E||^2)+ per line: a Wiener weight, so a line whose error is at its
// noise floor is not driven by its noise; g0 = secant_first_gain before the first pair, 1
// after (Newton). On a linear plant with exact pairs the iteration ends after the first
// corrected step wherever the pairs span the band (tests/control/test_iterate_secant.cpp).
//
// The first step, before any pair, has one more measurement: D0's run against the rest state
// (no drive, no response). Around each line (+-kSecantRestWindow of a band) it fits one
// complex gain c = sum u^H C0 / sum u^H u (u = U0 = R), and where c explains at least
// kSecantRestMinExplained of D0's error there (|sum u^H E0|^2 / (sum ||u||^2 sum ||E0||^2)),
// the first step is E / c instead of E: an FRF turned by 180 degrees over a band is then
// undone by the first step instead of doubling the error. Elsewhere the FRF is trusted: on an
// accurate FRF D0's error is mostly the rig's repeatable distortion, not a gain error, and a
// gain fitted to it would only add the distortion's chance correlation with R. This pair
// does not enter the bands' sums: it is a secant from the rest state, not the local slope
// that Newton's later steps need. It stays as their prior (line_fit's kLineFitPrior, c0 of a
// band the mean of its lines'), so that where few pairs excite a direction of G the fit
// leans on D0's gain there, not on the FRF that D0 showed wrong.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "control/iterate/line_kernels.hpp"

namespace shake::control::iterate::detail {

template <int N>
using Mat = Eigen::Matrix<cplx, N, N, Eigen::ColMajor, (N == Eigen::Dynamic ? kMaxChannels : N),
                          (N == Eigen::Dynamic ? kMaxChannels : N)>;

/// W = (G^H G + mu I)^-1 G^H, mu = this x the mean of G's squared singular values: G^-1 to
/// round-off where G is well conditioned, bounded where the fit made it (near) singular.
inline constexpr double kSecantInverseRidge = 1e-9;

/// Bounds of a line's correction and trust: the step on a line is at most this many times
/// the band model's, and a line whose steps keep failing still moves by 1/16 of it.
inline constexpr double kSecantMaxLineCorrection = 4.0;
inline constexpr double kSecantMinTrust = 1.0 / 16.0;

/// The first step's gains from D0's run against rest: the window around a line, as a share
/// of a band (+-0.15 Hz with 1 Hz bands), and the share of D0's error a gain must explain.
inline constexpr double kSecantRestWindow = 0.15;
inline constexpr double kSecantRestMinExplained = 0.5;

/// Prior variance of each entry of G - c0 I (an rms deviation of 0.22): against it the ridge
/// weighs what a band's pairs leave unexplained.
inline constexpr double kSecantPriorVariance = 0.05;

struct SecantSettings {
  double scale = 1.0;       ///< the played drive was scale * planned
  double first_gain = 1.0;  ///< g0 before the first secant pair
  double tolerance = 1e-5;  ///< freeze threshold on ||E|| / ||R||
};

/// Number of bands of `band_lines` lines covering `lines`.
inline Eigen::Index secant_bands(Eigen::Index lines, Eigen::Index band_lines) {
  return (lines + band_lines - 1) / band_lines;
}

/// G of a band from its sums, ridge towards the prior c0 I: (yu + lambda c0 I)(uu + lambda I)^-1,
/// through the Hermitian positive definite uu + lambda I (its Cholesky factor).
template <int N>
void band_model_error(const MatMap<N>& uu, const MatMap<N>& yu, double lambda, cplx c0,
                      Mat<N>& g, Mat<N>& scratch) {
  scratch = uu;
  scratch.diagonal().array() += lambda;
  g = yu;
  g.diagonal().array() += lambda * c0;
  // G A = B  <=>  A^H G^H = B^H, and A is Hermitian.
  Mat<N> gh = scratch.llt().solve(g.adjoint());
  g = gh.adjoint();
}

/// The line's own scalar model c (G_l = c I, ridge towards its prior c0 with the noise variance
/// `lambda` of one component of a run difference) when it explains the line's pairs clearly
/// better than its band's G (residual under a quarter of the band's, beyond the noise), else
/// nothing.
inline bool line_scalar_model(const IterationState& st, Eigen::Index l, double lambda,
                              double noise2, cplx& c) {
  const double pairs = st.line_fit(kLineFitPairs, l).real();
  if (pairs < 1.0) return false;
  const cplx uy = st.line_fit(kLineFitUy, l);
  const double uu = st.line_fit(kLineFitUu, l).real();
  const double yy = st.line_fit(kLineFitYy, l).real();
  const double scalar_miss = std::max(0.0, yy - std::norm(uy) / uu);
  const double band_miss = st.line_fit(kLineFitBandMiss, l).real();
  // Strict: on a long record's noisy lines a scalar that wins by chance loses the band's
  // coupling between channels (El Centro, accurate FRF: 6.1 % at 4 runs against 5.9 %).
  if (!(band_miss > 4.0 * (scalar_miss + 4.0 * pairs * noise2))) return false;
  c = (uy + lambda * st.line_fit(kLineFitPrior, l)) / (uu + lambda);
  if (!(std::abs(c) >= 1.0 / kSecantMaxLineCorrection)) {
    c = std::abs(c) > 0.0 ? c / (std::abs(c) * kSecantMaxLineCorrection)
                          : cplx(1.0 / kSecantMaxLineCorrection, 0.0);
  }
  return true;
}

/// The first step's gain per line from D0's run (response c_new) against the rest state, into
/// line_fit's kLineFitPrior: c where one complex gain explains at least
/// kSecantRestMinExplained of D0's error around the line, 1 elsewhere (above).
template <int N>
void rest_gains(IterationState& st, const Spectra& c_new, const LineScales& scales,
                double scale) {
  const Eigen::Index lines = st.lines();
  // Per line: u^H y, u^H e, ||u||^2, ||e||^2, ||N||^2; prefix sums give every window's sums.
  using Sums = Eigen::Matrix<cplx, 5, Eigen::Dynamic>;
  Sums sums = Sums::Zero(5, lines + 1);
  Vec<N> u(st.channels()), e(st.channels());
  for (Eigen::Index l = 0; l < lines; ++l) {
    sums.col(l + 1) = sums.col(l);
    if (st.active[l] == 0 || st.frozen[l] != 0) continue;
    const auto y = col<N>(c_new, l);
    u = scale * col<N>(st.model_planned, l);
    e = col<N>(static_cast<const Spectra&>(st.reference), l) - y;
    sums(0, l + 1) += u.dot(y);
    sums(1, l + 1) += u.dot(e);
    sums(2, l + 1) += u.squaredNorm();
    sums(3, l + 1) += e.squaredNorm();
    sums(4, l + 1) += scales.noise_norm[l] * scales.noise_norm[l];
  }
  const auto half = std::max<Eigen::Index>(
      1, std::lround(kSecantRestWindow * static_cast<double>(st.band_lines)));
  for (Eigen::Index l = 0; l < lines; ++l) {
    cplx& c = st.line_fit(kLineFitPrior, l);
    c = cplx(1.0, 0.0);
    const Eigen::Index a = std::max<Eigen::Index>(0, l - half);
    const Eigen::Index b = std::min(lines, l + half + 1);
    const auto w = (sums.col(b) - sums.col(a)).eval();
    const double uu = w(2).real(), ee = w(3).real(), nn = w(4).real();
    if (!(uu > 0.0 && ee > 0.0)) continue;
    const double explained = std::norm(w(1)) / (uu * ee);
    // Ridge towards 1 by the window's whole noise energy (not a component's variance): a
    // strong pull where the window's signal is near its noise, none where D0 shows a gain.
    const cplx gain = (w(0) + nn) / (uu + nn);
    if (explained >= kSecantRestMinExplained &&
        std::abs(gain) >= 1.0 / kSecantMaxLineCorrection) {
      c = gain;
    }
  }
}

/// A band's prior c0 for its G: the mean of its live lines' (kLineFitPrior). Lines of both
/// signs in one band (a 180-degree turn that starts inside it) average to about 0, a prior
/// that would pull G towards singular: the FRF (1) is the prior there, and in a band with no
/// live line.
inline cplx band_prior(const IterationState& st, Eigen::Index first, Eigen::Index last) {
  cplx c0(0.0, 0.0);
  int live = 0;
  for (Eigen::Index l = first; l < last; ++l) {
    if (st.active[l] == 0 || st.frozen[l] != 0) continue;
    c0 += st.line_fit(kLineFitPrior, l);
    ++live;
  }
  if (live > 0) c0 /= static_cast<double>(live);
  return std::abs(c0) >= 1.0 / kSecantMaxLineCorrection ? c0 : cplx(1.0, 0.0);
}

/// Line l's secant pair of the run just played: u = U_k - U_k-1, y = C_k - C_k-1.
template <int N>
void pair_at(const IterationState& st, const Spectra& c_new, double scale, Eigen::Index l,
             Vec<N>& u, Vec<N>& y) {
  u = scale * col<N>(st.model_planned, l) - col<N>(st.model_input, l);
  y = col<N>(c_new, l) - col<N>(st.response, l);
}

/// After a control run of the secant method: the pairs into the bands' normal equations, each
/// band's G and W, each line's correction and trust, the freeze test and the next drive.
/// st.impedance holds J0 throughout.
template <int N>
void after_secant_control_run(IterationState& st, const Spectra& c_new, const LineScales& scales,
                              const SecantSettings& set) {
  const Eigen::Index n = st.channels();
  const Eigen::Index lines = st.lines();
  const Eigen::Index band = st.band_lines;
  const double tol2 = set.tolerance * set.tolerance;
  const bool paired = st.has_response;
  const double g0 = paired || st.carried_model != 0 ? 1.0 : set.first_gain;
  Vec<N> u(n), y(n), e(n), step(n), p(n);
  Mat<N> g(n, n), w(n, n), scratch(n, n);
  const bool first_step = !paired && st.carried_model == 0;
  if (first_step) rest_gains<N>(st, c_new, scales, set.scale);
  for (Eigen::Index first = 0; first < lines; first += band) {
    const Eigen::Index last = std::min(lines, first + band);
    const Eigen::Index bi = first / band;
    auto uu = block<N>(st.band_uu, bi);
    auto yu = block<N>(st.band_yu, bi);
    // 1. This run's pairs into the band's sums.
    double noise2 = 0.0;
    int live_lines = 0;
    for (Eigen::Index l = first; l < last; ++l) {
      if (st.active[l] == 0 || st.frozen[l] != 0) continue;
      if (paired) {
        pair_at<N>(st, c_new, set.scale, l, u, y);
        uu.noalias() += u * u.adjoint();
        yu.noalias() += y * u.adjoint();
      }
      noise2 += scales.noise_norm[l] * scales.noise_norm[l];
      ++live_lines;
    }
    // 2. The band's model error and its inverse; identity until a pair was measured.
    const bool measured = live_lines > 0 && uu.diagonal().real().sum() > 0.0;
    if (measured) {
      const cplx c0 = band_prior(st, first, last);
      const double trace = uu.diagonal().real().sum() / static_cast<double>(n);
      const double lambda =
          std::max(2.0 * noise2 / static_cast<double>(live_lines * n), 1e-12 * trace);
      band_model_error<N>(uu, yu, lambda, c0, g, scratch);
      // What this run's pairs leave unexplained (their noise and the rig's distortion, which
      // moves with the drive on lines the step did not aim at) is noise to the fit too: where
      // its variance over the prior's exceeds the noise ridge above (that of a unit prior),
      // the fit is made again with it.
      if (paired) {
        double miss = 0.0;
        for (Eigen::Index l = first; l < last; ++l) {
          if (st.active[l] == 0 || st.frozen[l] != 0) continue;
          pair_at<N>(st, c_new, set.scale, l, u, y);
          miss += (y - g * u).squaredNorm();
        }
        const double model_lambda =
            miss / static_cast<double>(live_lines * n) / kSecantPriorVariance;
        if (model_lambda > lambda) band_model_error<N>(uu, yu, model_lambda, c0, g, scratch);
      }
      scratch = g.adjoint() * g;
      const double mean_sv2 = scratch.diagonal().real().sum() / static_cast<double>(n);
      scratch.diagonal().array() += kSecantInverseRidge * mean_sv2;
      w = scratch.llt().solve(g.adjoint());
    } else {
      g.setIdentity();
      w.setIdentity();
    }
    // 3. Per line: the pair against the band's model (the line's correction), the trust test
    //    of the step just played, then the played drive becomes D_k, U_k, C_k.
    for (Eigen::Index l = first; l < last; ++l) {
      auto U = col<N>(st.model_input, l);
      auto C = col<N>(st.response, l);
      const auto Cn = col<N>(c_new, l);
      const bool live = st.active[l] != 0 && st.frozen[l] == 0;
      if (live && paired) {
        const double n2 = scales.noise_norm[l] * scales.noise_norm[l];
        pair_at<N>(st, c_new, set.scale, l, u, y);
        p.noalias() = y - g * u;
        st.line_fit(kLineFitUy, l) += u.dot(y);  // u^H y
        st.line_fit(kLineFitUu, l) += u.squaredNorm();
        st.line_fit(kLineFitYy, l) += y.squaredNorm();
        st.line_fit(kLineFitBandMiss, l) += p.squaredNorm();
        st.line_fit(kLineFitPairs, l) += 1.0;
        // A step planned from a measured model that left the line worse than it found it
        // halves the line's trust; one that worked restores it.
        if (st.gain_source[l] == GainSource::Measured) {
          const auto R = col<N>(static_cast<const Spectra&>(st.reference), l);
          const double before = (R - C).norm();
          const double after = (R - Cn).norm();
          cplx& t = st.line_fit(kLineFitTrust, l);
          // Worse: by 10 % and twice the noise of a run difference (a line at its floor moves
          // by its noise either way; a looser test halved the trust of converged lines by chance).
          const double trust = after > 1.1 * before + 2.0 * std::sqrt(2.0 * n2)
                                   ? std::max(kSecantMinTrust, 0.5 * t.real())
                                   : std::min(1.0, 2.0 * t.real());
          t = cplx(trust, 0.0);
        }
      }
      U = set.scale * col<N>(st.model_planned, l);
      col<N>(st.drive, l) = set.scale * col<N>(st.planned, l);
      C = Cn;
    }
    if (live_lines == 0) {
      for (Eigen::Index l = first; l < last; ++l) {
        col<N>(st.planned, l) = col<N>(st.drive, l);
        col<N>(st.model_planned, l) = col<N>(st.model_input, l);
        st.gain_source[l] = GainSource::None;
      }
      continue;
    }
    // 4. Freeze test and the next drive, D = J0 (U + g t W E), W = G_b^-1 or 1 / c.
    for (Eigen::Index l = first; l < last; ++l) {
      auto U = col<N>(st.model_input, l);
      auto Up = col<N>(st.model_planned, l);
      auto P = col<N>(st.planned, l);
      const auto R = col<N>(static_cast<const Spectra&>(st.reference), l);
      const auto C = col<N>(static_cast<const Spectra&>(st.response), l);
      e = R - C;
      const double e2 = e.squaredNorm();
      if (st.active[l] != 0 && st.frozen[l] == 0 &&
          e2 < tol2 * scales.reference_norm[l] * scales.reference_norm[l]) {
        st.frozen[l] = 1;
      }
      if (st.active[l] == 0 || st.frozen[l] != 0) {
        Up = U;
        P = col<N>(st.drive, l);
        st.gain_source[l] = GainSource::None;
        continue;
      }
      const double n2 = scales.noise_norm[l] * scales.noise_norm[l];
      const double gain = e2 > 0.0 ? g0 * std::max(0.0, 1.0 - n2 / e2) : 0.0;
      const double trust = st.line_fit(kLineFitTrust, l).real();
      cplx c;
      if (measured && line_scalar_model(st, l, 2.0 * n2 / static_cast<double>(n), n2, c)) {
        step = e / c;
      } else if (first_step) {
        step = e / st.line_fit(kLineFitPrior, l);
      } else {
        step.noalias() = w * e;
      }
      const double factor = gain * trust;
      Up = U + factor * step;
      P.noalias() = block<N>(st.impedance, l) * Up;
      st.alpha[l] = first_step ? factor / st.line_fit(kLineFitPrior, l) : cplx(factor, 0.0);
      st.gain_source[l] = measured ? GainSource::Measured : GainSource::Nominal;
    }
  }
}

}  // namespace shake::control::iterate::detail
