// Metrics of one table run, per channel: tracking error (tracking_error.hpp) and the 5 %-damped
// pseudo-acceleration response spectra of target and achieved motion (response_spectrum.hpp)
// with the share of periods (0.05-5 s) where they differ by more than +-10 %.
//
// The tracking error is taken in the control band when one is given: the achieved motion is
// band-passed (zero phase, flat on the band, band_pass.hpp) before it is compared, as a TWR
// controller's error is. The measured motion also holds what no drive correction can touch:
// sensor noise and the loop's own high-frequency content above the band. That part stays in
// `error_broadband` (the raw comparison), reported beside it. The band-pass's edges are narrow
// (metrics_band_pass): with band_pass's default low-pass edge (hi / 4 wide) the loaded rig's
// own vertical motion at 20-25 Hz, which the iteration never drives, was 3-4 % of El Centro's
// Z in the "in-band" error (docs/iteration.md, "How the error is measured").
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "control/metrics/tracking_error.hpp"
#include "control/signal/band_pass.hpp"

namespace shake::control::metrics {

struct MetricsSettings {
  double damping = 0.05;
  double period_min_s = 0.05;
  double period_max_s = 5.0;
  int periods = 100;
  double spectrum_band = 0.10;  ///< achieved / target outside 1 +- band counts as a miss
  std::optional<std::array<double, 2>> band_hz;  ///< control band of the tracking error
};

struct ChannelMetrics {
  TrackingError error;                  ///< in the control band (or raw without a band)
  TrackingError error_broadband;        ///< raw achieved motion against the target
  double spectrum_share_outside = 0.0;  ///< 0..1
};

struct RunMetrics {
  std::vector<ChannelMetrics> channels;
  Eigen::VectorXd periods_s;
  Eigen::MatrixXd psa_target;    ///< periods x channels, unit of the signals (g)
  Eigen::MatrixXd psa_achieved;  ///< periods x channels
};

/// The metric's band-pass of a control band: flat on [lo, hi], to 0 at lo / 2 and at 1.01 hi.
BandPassSpec metrics_band_pass(const std::array<double, 2>& band_hz);

/// target and achieved: samples x channels (g) of the same run, e.g. with the padding cut off.
/// Throws std::invalid_argument on mismatched shapes.
RunMetrics evaluate_run(const Eigen::Ref<const Eigen::MatrixXd>& target,
                        const Eigen::Ref<const Eigen::MatrixXd>& achieved, double fs_hz,
                        const MetricsSettings& settings = {});

}  // namespace shake::control::metrics
