#include "control/metrics/run_metrics.hpp"

#include <stdexcept>
#include <string>

#include "control/metrics/response_spectrum.hpp"

namespace shake::control::metrics {

BandPassSpec metrics_band_pass(const std::array<double, 2>& band_hz) {
  // 0.2 Hz at 20 Hz: some lines even at a short record's spacing (0.05 Hz at 20 s); the edge
  // rings for a few seconds, which band_pass pads for.
  return {band_hz[0], band_hz[1], 0.5 * band_hz[0], 0.01 * band_hz[1]};
}

RunMetrics evaluate_run(const Eigen::Ref<const Eigen::MatrixXd>& target,
                        const Eigen::Ref<const Eigen::MatrixXd>& achieved, double fs_hz,
                        const MetricsSettings& settings) {
  if (target.rows() != achieved.rows() || target.cols() != achieved.cols()) {
    throw std::invalid_argument("run metrics: target is " + std::to_string(target.rows()) + " x " +
                                std::to_string(target.cols()) + ", achieved " +
                                std::to_string(achieved.rows()) + " x " +
                                std::to_string(achieved.cols()));
  }
  // Zero-phase band-limit of the achieved motion: flat on the band, edges outside it.
  Eigen::MatrixXd in_band;
  if (settings.band_hz) {
    in_band = band_pass(achieved, fs_hz, metrics_band_pass(*settings.band_hz));
  }
  RunMetrics m;
  m.periods_s = log_periods(settings.period_min_s, settings.period_max_s, settings.periods);
  m.psa_target.resize(m.periods_s.size(), target.cols());
  m.psa_achieved.resize(m.periods_s.size(), target.cols());
  for (Eigen::Index c = 0; c < target.cols(); ++c) {
    ChannelMetrics ch;
    ch.error_broadband = tracking_error(target.col(c), achieved.col(c));
    ch.error =
        settings.band_hz ? tracking_error(target.col(c), in_band.col(c)) : ch.error_broadband;
    m.psa_target.col(c) =
        pseudo_acceleration_spectrum(target.col(c), fs_hz, m.periods_s, settings.damping);
    m.psa_achieved.col(c) =
        pseudo_acceleration_spectrum(achieved.col(c), fs_hz, m.periods_s, settings.damping);
    ch.spectrum_share_outside =
        share_outside(m.psa_target.col(c), m.psa_achieved.col(c), settings.spectrum_band);
    m.channels.push_back(ch);
  }
  return m;
}

}  // namespace shake::control::metrics
