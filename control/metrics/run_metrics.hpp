// Metrics of one table run, per channel: tracking error (tracking_error.hpp) and the 5 %-damped
// pseudo-acceleration response spectra of target and achieved motion (response_spectrum.hpp)
// with the share of periods (0.05-5 s) where they differ by more than +-10 %.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "control/metrics/tracking_error.hpp"

namespace shake::control::metrics {

struct MetricsSettings {
  double damping = 0.05;
  double period_min_s = 0.05;
  double period_max_s = 5.0;
  int periods = 100;
  double spectrum_band = 0.10;  ///< achieved / target outside 1 +- band counts as a miss
};

struct ChannelMetrics {
  TrackingError error;
  double spectrum_share_outside = 0.0;  ///< 0..1
};

struct RunMetrics {
  std::vector<ChannelMetrics> channels;
  Eigen::VectorXd periods_s;
  Eigen::MatrixXd psa_target;    ///< periods x channels, unit of the signals (g)
  Eigen::MatrixXd psa_achieved;  ///< periods x channels
};

/// target and achieved: samples x channels (g) of the same run, e.g. with the padding cut off.
/// Throws std::invalid_argument on mismatched shapes.
RunMetrics evaluate_run(const Eigen::Ref<const Eigen::MatrixXd>& target,
                        const Eigen::Ref<const Eigen::MatrixXd>& achieved, double fs_hz,
                        const MetricsSettings& settings = {});

}  // namespace shake::control::metrics
