#include "control/identify/noise_floor.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace shake::control {

NoiseFloor measure_noise_floor(const TimeSignals& y, double fs_hz, const WelchOptions& options,
                               std::vector<std::string> channels) {
  if (static_cast<Eigen::Index>(channels.size()) != y.cols()) {
    throw std::invalid_argument("measure_noise_floor: channel names do not match the record");
  }
  NoiseFloor out;
  out.channels = std::move(channels);
  out.fs_hz = fs_hz;
  out.psd = welch_psd(y, fs_hz, options);
  out.f_hz.resize(out.psd.cols());
  for (Eigen::Index k = 0; k < out.f_hz.size(); ++k)
    out.f_hz[k] = line_frequency_hz(k, options.segment, fs_hz);
  const Eigen::RowVectorXd mean = y.colwise().mean();
  out.rms = ((y.rowwise() - mean).colwise().squaredNorm() / static_cast<double>(y.rows()))
                .cwiseSqrt()
                .transpose();
  return out;
}

Eigen::MatrixXd signal_to_noise(const Eigen::MatrixXd& response_psd, const NoiseFloor& floor) {
  if (response_psd.rows() != floor.psd.rows() || response_psd.cols() != floor.psd.cols()) {
    throw std::invalid_argument("signal_to_noise: PSD shapes differ (same Welch options needed)");
  }
  Eigen::MatrixXd snr(response_psd.rows(), response_psd.cols());
  for (Eigen::Index k = 0; k < snr.cols(); ++k)
    for (Eigen::Index i = 0; i < snr.rows(); ++i)
      snr(i, k) = floor.psd(i, k) > 0.0 ? response_psd(i, k) / floor.psd(i, k)
                                        : std::numeric_limits<double>::infinity();
  return snr;
}

}  // namespace shake::control
