#include "control/reference/synthetic_earthquake.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "control/reference/conditioning.hpp"
#include "control/signal/complex_normal.hpp"
#include "control/signal/fft.hpp"

namespace shake::control {
namespace {

double kanai_tajimi_clough_penzien(double w, double wg, double zg, double wf, double zf) {
  const double w2 = w * w, wg2 = wg * wg, wf2 = wf * wf;
  const double kt =
      (wg2 * wg2 + 4.0 * zg * zg * wg2 * w2) / ((wg2 - w2) * (wg2 - w2) + 4.0 * zg * zg * wg2 * w2);
  const double cp = w2 * w2 / ((wf2 - w2) * (wf2 - w2) + 4.0 * zf * zf * wf2 * w2);
  return kt * cp;
}

double envelope(double t, const SyntheticSpec& s) {
  if (t < s.rise_s) return (t / s.rise_s) * (t / s.rise_s);
  if (t <= s.strong_until_s) return 1.0;
  const double c = -std::log(0.05) / std::max(s.duration_s - s.strong_until_s, 1e-3);
  return std::exp(-c * (t - s.strong_until_s));
}

}  // namespace

Reference synthetic_earthquake(const SyntheticSpec& spec, std::uint64_t seed) {
  const auto n = static_cast<Eigen::Index>(std::llround(spec.duration_s * spec.fs_hz));
  RealFft fft(n, 3);
  Spectra A = Spectra::Zero(3, fft.lines());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const double two_pi = 2.0 * std::numbers::pi;
  for (Eigen::Index k = 1; k < fft.lines(); ++k) {
    const double w = two_pi * line_frequency_hz(k, n, spec.fs_hz);
    for (Eigen::Index c = 0; c < 3; ++c) {
      const double wg = two_pi * (c == 2 ? spec.vertical_ground_hz : spec.ground_hz);
      const double s = kanai_tajimi_clough_penzien(
          w, wg, spec.ground_damping, two_pi * spec.high_pass_hz, spec.high_pass_damping);
      A(c, k) = std::sqrt(s) * complex_normal(normal, rng);
    }
  }
  TimeSignals ground;
  fft.inverse(A, ground);
  for (Eigen::Index t = 0; t < n; ++t)
    ground.row(t) *= envelope(static_cast<double>(t) / spec.fs_hz, spec);
  // Six records: the three directions on table 1, the same on table 2 later by the delay.
  const char* names[6] = {"X1", "Y1", "Z1", "X2", "Y2", "Z2"};
  RecordSet records;
  for (int c = 0; c < 6; ++c) {
    Record r;
    r.channel = names[c];
    r.source = "synthetic (Kanai-Tajimi, seed " + std::to_string(seed) + ")";
    r.dt_s = 1.0 / spec.fs_hz;
    r.g = ground.col(c % 3);
    r.delay_s = c < 3 ? 0.0 : spec.wave_passage_delay_s;
    records.push_back(std::move(r));
  }
  ConditioningSpec cs;
  cs.fs_hz = spec.fs_hz;
  cs.band_hz = spec.band_hz;
  cs.taper_s = spec.taper_s;
  cs.lead_s = spec.lead_s;
  const double v = spec.vertical_ratio * spec.peak_g;
  // One scale per direction (from table 1), so the two tables keep the same motion.
  Conditioned out = condition(records, cs);
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double target = c == 2 ? v : spec.peak_g;
    const double peak = std::max(out.reference.g.col(c).cwiseAbs().maxCoeff(),
                                 out.reference.g.col(c + 3).cwiseAbs().maxCoeff());
    out.reference.g.col(c) *= target / peak;
    out.reference.g.col(c + 3) *= target / peak;
  }
  return out.reference;
}

}  // namespace shake::control
