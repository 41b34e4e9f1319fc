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
  double per_unit = 1.0;    ///< the factor the loader applied, the file's unit to g
  /// A rotation's channel (take_as_rotation()): `g` holds rad/s^2, the file's own numbers.
  bool angular = false;
  Eigen::VectorXd g;     ///< acceleration, g (rad/s^2 when `angular`)
  double delay_s = 0.0;  ///< extra start delay (wave passage), applied by conditioning
  double scale = 1.0;    ///< factor applied before conditioning (e.g. a component's share)
};

using RecordSet = std::vector<Record>;

/// `r` drives a rotation: a reference file's columns for rotations hold rad/s^2 (a CSV's
/// `# unit:` names its translations' unit), so the loader's conversion to g is undone.
inline void take_as_rotation(Record& r) {
  if (r.angular) return;
  if (r.per_unit != 0.0) r.g /= r.per_unit;
  r.per_unit = 1.0;
  r.units = "rad/s^2";
  r.angular = true;
}

/// A conditioned multi-channel reference: acceleration in g (rad/s^2 for a rotation's
/// channel, config::channel_unit()), samples x channels at fs.
struct Reference {
  std::vector<std::string> channels;
  double fs_hz = 0.0;
  TimeSignals g;
  [[nodiscard]] double duration_s() const { return static_cast<double>(g.rows()) / fs_hz; }
};

}  // namespace shake::control
