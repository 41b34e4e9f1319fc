#include "control/reference/fit_advice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace shake::control {

namespace {

/// `x` rounded down to two significant digits (0.6234 -> 0.62, 0.0789 -> 0.078).
double floor_2_digits(double x) {
  const double step = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  return std::floor(x / step * (1.0 + 1e-12)) * step;
}

/// `x` rounded up to 0.01 Hz, the printed resolution.
double ceil_centi(double x) {
  return std::ceil(x * 100.0 - 1e-9) / 100.0;
}

bool fits_at(const ReferenceBuilder& build, const config::RigConfig& rig,
             std::array<double, 2> band) {
  return check_motion(build(band), rig).fits();
}

}  // namespace

std::string FitAdvice::report() const {
  char line[300];
  std::snprintf(line, sizeof line,
                "every channel scaled by %#.2g (--amplitude-scale %#.2g: the ratios between "
                "channels kept, %.0f %% margin)",
                amplitude_scale, amplitude_scale, 100.0 * margin);
  std::string scale = line;
  if (!scale_into_noise.empty()) {
    std::string names;
    for (const auto& n : scale_into_noise) names += (names.empty() ? "" : ", ") + n;
    scale += ", which puts " + names +
             " within the measured noise (the relative RMSE the "
             "noise alone leaves)";
  }
  std::string high_pass;
  if (high_pass_hz > 0.0) {
    std::snprintf(line, sizeof line, "a high-pass at %.2f Hz (--band %.2f:%g)", high_pass_hz,
                  high_pass_hz, high_band_hz);
    high_pass = line;
  }
  if (high_pass.empty()) return "fits with " + scale + "\n";
  if (!scale_into_noise.empty()) {
    return "fits with " + high_pass +
           ", which keeps every channel above the noise floor, or with " + scale + "\n";
  }
  return "fits with " + scale + " or with " + high_pass + "\n";
}

FitAdvice advise_fit(const MotionCheck& check, const config::RigConfig& rig,
                     const ReferenceBuilder& build, std::array<double, 2> band_hz, double margin,
                     const std::vector<ChannelNoise>* noise) {
  if (!(margin >= 0.0 && margin < 0.5)) throw std::invalid_argument("advise_fit: margin");
  FitAdvice advice;
  advice.margin = margin;
  advice.high_band_hz = band_hz[1];
  double worst = 0.0;
  bool stroke_binds = false, accelerations_fit = true;
  for (const auto& c : check.channels) {
    worst = std::max(worst, c.worst_ratio);
    stroke_binds = stroke_binds || c.peak_displacement_m > c.limit_displacement_m ||
                   c.peak_velocity_mps > c.limit_velocity_mps;
    accelerations_fit = accelerations_fit && c.peak_g <= c.limit_g;
  }
  if (worst <= 0.0) return advice;
  // Everything is linear in the amplitude: worst x scale is the tightest share.
  advice.amplitude_scale = floor_2_digits((1.0 - margin) / std::max(worst, 1.0));
  if (noise != nullptr) {
    for (const ChannelNoise& c : *noise) {  // the noise stays; the reference shrinks
      const double scaled = c.floor_rel() / advice.amplitude_scale;
      if (!(c.reference_rms_g > 0.0) || !(scaled > kNoiseWarnShare)) continue;
      char text[64];
      std::snprintf(text, sizeof text, "%s (%.1f %%)", c.channel.c_str(), 100.0 * scaled);
      advice.scale_into_noise.emplace_back(text);
    }
  }

  if (stroke_binds && accelerations_fit) {
    double lo = std::max(band_hz[0], 0.01), hi = 0.5 * band_hz[1];
    if (fits_at(build, rig, {hi, band_hz[1]})) {
      // Bisection to the printed resolution (geometric: corners spread over decades).
      while (hi - lo > 0.005) {
        const double mid = std::sqrt(lo * hi);
        (fits_at(build, rig, {mid, band_hz[1]}) ? hi : lo) = mid;
      }
      // The corner printed is the one checked: rounded up, and up again while it does not
      // fit (fitting is not quite monotonic in the corner).
      double corner = ceil_centi(hi);
      for (int i = 0; i < 20 && !fits_at(build, rig, {corner, band_hz[1]}); ++i) corner += 0.01;
      if (fits_at(build, rig, {corner, band_hz[1]})) advice.high_pass_hz = corner;
    }
  }
  return advice;
}

}  // namespace shake::control
