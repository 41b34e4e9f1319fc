#include "daemon/jobs/campaign_probe.hpp"

#include <algorithm>
#include <cmath>

#include "control/signal/spectra.hpp"

namespace shake::daemon {

Eigen::Index probe_line(const config::RigConfig& rig, Eigen::Index samples) {
  const auto line = static_cast<Eigen::Index>(
      std::lround(rig.iteration.probe_hz * static_cast<double>(samples) / rig.fs_hz));
  return std::clamp<Eigen::Index>(line, 0, samples / 2);
}

double probe_line_hz(const config::RigConfig& rig, Eigen::Index samples) {
  return control::line_frequency_hz(probe_line(rig, samples), samples, rig.fs_hz);
}

ProbeLine probe_of(const control::iterate::SpectralIteration& core, const config::RigConfig& rig,
                   Eigen::Index samples) {
  const Eigen::Index line = probe_line(rig, samples);
  ProbeLine p;
  if (line >= core.alpha().size()) return p;
  p.alpha = core.alpha()(line);
  const auto j = core.impedance()[line];
  for (Eigen::Index c = 0; c < j.rows() && c < j.cols(); ++c) p.impedance_diag.push_back(j(c, c));
  return p;
}

}  // namespace shake::daemon
