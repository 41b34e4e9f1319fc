// Identification on the rig: a background-noise run, a random-excitation run, H1 + coherence.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/identify/coherence_gate.hpp"
#include "control/identify/excitation.hpp"
#include "control/identify/frf.hpp"
#include "control/identify/noise_floor.hpp"
#include "control/reference/noise_check.hpp"
#include "daemon/jobs/table_player.hpp"

namespace shake::daemon {

struct NoiseRun {
  Eigen::MatrixXd response_g;  ///< samples x channels, drive held at zero
  ActuatorRecord actuators;    ///< what the actuators did meanwhile (config `recording`)
  control::NoiseFloor floor;
};

struct IdentifyResult {
  RunOutcome outcome = RunOutcome::Pending;  ///< Completed, or why it ended early
  /// When a run ended early: which (noise, excitation) and its samples up to the end.
  std::string interrupted_stage;
  std::int64_t interrupted_samples = 0;
  Eigen::MatrixXd interrupted_response_g;
  ActuatorRecord interrupted_actuators;
  NoiseRun noise;
  control::Excitation excitation;
  Eigen::MatrixXd response_g;  ///< of the excitation run
  ActuatorRecord actuators;    ///< of the excitation run
  control::Frf frf;
  control::CoherenceGateResult gate;
  [[nodiscard]] bool ok() const { return outcome == RunOutcome::Completed && gate.passed; }
};

/// Stage names passed to the progress callback: "noise", "excitation".
using StageProgress = std::function<void(const std::string& stage, double fraction)>;

/// The background-noise record: the table holds still for identification.noise_duration_s.
NoiseRun measure_noise(const config::RigConfig& rig, TablePlayer& player,
                       const StageProgress& progress, RunOutcome& outcome,
                       std::int64_t* samples_played = nullptr);

/// Noise floor (Welch PSD) from a quiet record, with the rig's Welch settings.
using control::noise_floor_of;

/// The expected |FFT| of the background noise of an n-sample run, per channel and line
/// (the iteration's noise floor): |N(f)| = sqrt(n fs S(f) / 2) for a one-sided PSD S.
control::Spectra noise_spectrum_for_run(const control::NoiseFloor& floor, Eigen::Index n_samples);

/// Noise run, excitation run, H1 and the coherence gate of the rig's identification section.
IdentifyResult identify_rig(const config::RigConfig& rig, TablePlayer& player,
                            const StageProgress& progress);

/// H1 of a recorded excitation run with the rig's Welch settings and channel names.
control::Frf estimate_rig_frf(const config::RigConfig& rig, const Eigen::MatrixXd& drive_m,
                              const Eigen::MatrixXd& response_g);

}  // namespace shake::daemon
