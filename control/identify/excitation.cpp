#include "control/identify/excitation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>

#include "control/signal/complex_normal.hpp"
#include "control/signal/fft.hpp"
#include "control/signal/window.hpp"

namespace shake::control {
namespace {

void fade(TimeSignals& x, Eigen::Index ramp) {
  const Eigen::Index n = x.rows(), r = std::min(ramp, n / 2);
  for (Eigen::Index t = 0; t < r; ++t) {
    const double g = cosine_ramp(static_cast<double>(t) / static_cast<double>(r));
    x.row(t) *= g;
    x.row(n - 1 - t) *= g;
  }
}

}  // namespace

ExcitationSpec excitation_spec_from_rig(const config::RigConfig& rig) {
  ExcitationSpec s;
  for (const auto& c : rig.channels) {
    s.channels.push_back(c.name);
    s.dofs.push_back(c.dof);
  }
  const auto& id = rig.identification;
  s.fs_hz = rig.fs_hz;
  s.duration_s = id.duration_s;
  s.band_hz = id.band_hz;
  s.rms_g = id.excitation_rms_g;
  s.rms_radps2 = id.excitation_rms_radps2;
  s.fade_s = id.fade_s;
  s.gravity_mps2 = rig.gravity_mps2;
  s.limits = rig.limits;
  s.seed = id.seed;
  return s;
}

std::vector<DrivePeaks> drive_peaks(const TimeSignals& d, double fs_hz, double gravity_mps2) {
  std::vector<DrivePeaks> peaks(static_cast<std::size_t>(d.cols()));
  for (Eigen::Index c = 0; c < d.cols(); ++c) {
    DrivePeaks& p = peaks[static_cast<std::size_t>(c)];
    p.displacement_m = d.col(c).cwiseAbs().maxCoeff();
    for (Eigen::Index t = 1; t + 1 < d.rows(); ++t) {
      const double v = (d(t + 1, c) - d(t - 1, c)) * 0.5 * fs_hz;
      const double a = (d(t + 1, c) - 2.0 * d(t, c) + d(t - 1, c)) * fs_hz * fs_hz;
      p.velocity_mps = std::max(p.velocity_mps, std::abs(v));
      p.acceleration_g = std::max(p.acceleration_g, std::abs(a) / gravity_mps2);
    }
  }
  return peaks;
}

Excitation make_excitation(const ExcitationSpec& spec) {
  const Eigen::Index m = static_cast<Eigen::Index>(spec.channels.size());
  if (m == 0 || spec.dofs.size() != spec.channels.size()) {
    throw std::invalid_argument("make_excitation: one DOF per named channel needed");
  }
  const auto n = static_cast<Eigen::Index>(std::llround(spec.duration_s * spec.fs_hz));
  if (n < 16 || !(spec.band_hz[1] > spec.band_hz[0]) || !(spec.rms_g > 0.0)) {
    throw std::invalid_argument("make_excitation: need a duration, a band and an RMS");
  }
  RealFft fft(n, m);
  Spectra A = Spectra::Zero(m, fft.lines());
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal;
  const double lo = spec.band_hz[0], hi = spec.band_hz[1];
  for (Eigen::Index k = 1; k < fft.lines(); ++k) {
    const double f = line_frequency_hz(k, n, spec.fs_hz);
    const double shape = band_gain(f, lo, hi, 0.5 * lo, 0.25 * hi) *
                         std::min(1.0, (f / spec.corner_hz) * (f / spec.corner_hz));
    for (Eigen::Index c = 0; c < m; ++c) A(c, k) = shape * complex_normal(normal, rng);
  }
  // Scale each channel's acceleration to the RMS (Parseval on the one-sided spectrum).
  const auto rotation = [&](Eigen::Index c) {
    return config::is_rotation(spec.dofs[static_cast<std::size_t>(c)]);
  };
  for (Eigen::Index c = 0; c < m; ++c) {
    const double ms =
        2.0 * A.row(c).squaredNorm() / (static_cast<double>(n) * static_cast<double>(n));
    const double rms = rotation(c) ? spec.rms_radps2 : spec.rms_g * spec.gravity_mps2;
    if (ms > 0.0) A.row(c) *= rms / std::sqrt(ms);
  }
  Spectra D(m, fft.lines());
  D.col(0).setZero();
  for (Eigen::Index k = 1; k < fft.lines(); ++k) {
    const double w = 2.0 * std::numbers::pi * line_frequency_hz(k, n, spec.fs_hz);
    D.col(k) = -A.col(k) / (w * w);
  }
  Excitation out{spec.channels, spec.fs_hz, TimeSignals(n, m), {}, {}};
  fft.inverse(D, out.displacement_m);
  fade(out.displacement_m, static_cast<Eigen::Index>(std::llround(spec.fade_s * spec.fs_hz)));
  out.peaks = drive_peaks(out.displacement_m, spec.fs_hz, spec.gravity_mps2);
  for (Eigen::Index c = 0; c < m; ++c) {
    DrivePeaks& p = out.peaks[static_cast<std::size_t>(c)];
    if (rotation(c)) {  // drive_peaks divided its angular acceleration by g
      p.acceleration_g *= spec.gravity_mps2;
    }
    const auto axis = static_cast<std::size_t>(spec.dofs[static_cast<std::size_t>(c)]) % 3;
    const double ratio =
        (rotation(c) ? p.displacement_m / spec.limits.rotation_rad
                     : std::max({p.displacement_m / spec.limits.displacement_m[axis],
                                 p.velocity_mps / spec.limits.velocity_mps[axis],
                                 p.acceleration_g / spec.limits.acceleration_g[axis]})) /
        spec.limit_margin;
    if (ratio <= 1.0) continue;
    out.displacement_m.col(c) /= ratio;
    p.displacement_m /= ratio, p.velocity_mps /= ratio, p.acceleration_g /= ratio;
    char note[200];
    std::snprintf(note, sizeof note,
                  "channel %s: excitation scaled by %.3f to stay within %.0f %% of the limits",
                  spec.channels[static_cast<std::size_t>(c)].c_str(), 1.0 / ratio,
                  100.0 * spec.limit_margin);
    out.notes.emplace_back(note);
  }
  return out;
}

}  // namespace shake::control
