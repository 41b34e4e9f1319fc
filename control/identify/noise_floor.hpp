// Background noise of the responses: a record taken with the drive held (outputs at their
// hold values, inputs recorded), reduced to a Welch PSD per response and its RMS.
//
// A response line whose PSD is within a factor of this floor carries no usable signal: the
// identification and the iteration hold such lines instead of fitting noise.
#pragma once

#include <string>
#include <vector>

#include "control/signal/welch.hpp"

namespace shake::control {

struct NoiseFloor {
  std::vector<std::string> channels;
  double fs_hz = 0.0;
  Eigen::VectorXd f_hz;  ///< Welch grid
  Eigen::MatrixXd psd;   ///< channels x lines, units^2 / Hz
  Eigen::VectorXd rms;   ///< per channel, mean removed
};

/// Noise floor from a quiet record y (samples x channels) at fs.
NoiseFloor measure_noise_floor(const TimeSignals& y, double fs_hz, const WelchOptions& options,
                               std::vector<std::string> channels);

/// Per channel and line, PSD of a response record over the noise floor (same Welch options);
/// lines where the floor is zero get +inf.
Eigen::MatrixXd signal_to_noise(const Eigen::MatrixXd& response_psd, const NoiseFloor& floor);

}  // namespace shake::control
