// The probe line of a campaign: the iteration's state at one frequency after each control run
// (alpha_k and the impedance diagonal, the paper's Figs. 15-17), kept in summary.json.
#pragma once

#include <Eigen/Core>

#include "config/rig_config.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "daemon/jobs/campaign_summary.hpp"

namespace shake::daemon {

/// The line of a run of `samples` at fs nearest iteration.probe_hz.
Eigen::Index probe_line(const config::RigConfig& rig, Eigen::Index samples);
/// Its frequency (what summary.json's probe_hz records).
double probe_line_hz(const config::RigConfig& rig, Eigen::Index samples);
/// alpha and diag(J) of `core` at the probe line.
ProbeLine probe_of(const control::iterate::SpectralIteration& core, const config::RigConfig& rig,
                   Eigen::Index samples);

}  // namespace shake::daemon
