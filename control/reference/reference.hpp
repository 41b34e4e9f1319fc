// Reference motions: raw single-channel records as loaded, and the conditioned multi-channel
// reference the iteration tracks (table accelerations in g at the loop rate).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/signal/spectra.hpp"

namespace shake::control {

/// One loaded acceleration history, in g, uniformly sampled.
struct Record {
  std::string channel;  ///< rig channel it drives, e.g. "X1" (empty until mapped)
  std::string source;   ///< file (and column) it came from
  double dt_s = 0.0;
  std::string units = "g";  ///< units of the file (samples are converted to g)
  Eigen::VectorXd g;        ///< acceleration, g
  double delay_s = 0.0;     ///< extra start delay (wave passage), applied by conditioning
  double scale = 1.0;       ///< factor applied before conditioning (e.g. a component's share)
};

using RecordSet = std::vector<Record>;

/// A conditioned multi-channel reference: acceleration in g, samples x channels at fs.
struct Reference {
  std::vector<std::string> channels;
  double fs_hz = 0.0;
  TimeSignals g;
  [[nodiscard]] double duration_s() const { return static_cast<double>(g.rows()) / fs_hz; }
};

}  // namespace shake::control
