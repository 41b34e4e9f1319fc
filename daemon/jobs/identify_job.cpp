#include "daemon/jobs/identify_job.hpp"

#include <algorithm>
#include <cmath>

#include "control/identify/frf_interpolate.hpp"
#include "control/identify/h1_estimator.hpp"

namespace shake::daemon {

namespace {
control::WelchOptions welch_of(const config::RigConfig& rig) {
  control::WelchOptions w;
  w.segment = rig.identification.segment;
  w.overlap = rig.identification.overlap;
  return w;
}
}  // namespace

NoiseRun measure_noise(const config::RigConfig& rig, TablePlayer& player,
                       const StageProgress& progress, RunOutcome& outcome,
                       std::int64_t* samples_played) {
  const auto samples = static_cast<Eigen::Index>(
      std::llround(std::max(rig.identification.noise_duration_s, 1.0) * rig.fs_hz));
  const Eigen::MatrixXd still =
      Eigen::MatrixXd::Zero(samples, static_cast<Eigen::Index>(rig.channels.size()));
  PlayResult r = player.play(RunKind::Noise, still, [&](double f) {
    if (progress) progress("noise", f);
  });
  outcome = r.outcome;
  if (samples_played != nullptr) *samples_played = r.samples_played;
  NoiseRun run;
  run.response_g = std::move(r.response_g);
  run.actuators = std::move(r.actuators);
  if (outcome == RunOutcome::Completed) run.floor = noise_floor_of(rig, run.response_g);
  return run;
}

control::Spectra noise_spectrum_for_run(const control::NoiseFloor& floor, Eigen::Index n_samples) {
  const Eigen::VectorXd grid = control::run_grid(n_samples, floor.fs_hz);
  const auto channels = floor.psd.rows();
  control::Spectra out = control::Spectra::Zero(channels, grid.size());
  const Eigen::VectorXd& f = floor.f_hz;
  for (Eigen::Index l = 0; l < grid.size(); ++l) {
    // Linear interpolation of the PSD between Welch lines (held past the last one).
    const double x = grid(l);
    const auto upper = std::upper_bound(f.data(), f.data() + f.size(), x) - f.data();
    const Eigen::Index hi = std::clamp<Eigen::Index>(upper, 1, f.size() - 1);
    const Eigen::Index lo = hi - 1;
    const double w = std::clamp((x - f(lo)) / (f(hi) - f(lo)), 0.0, 1.0);
    for (Eigen::Index c = 0; c < channels; ++c) {
      const double psd = (1 - w) * floor.psd(c, lo) + w * floor.psd(c, hi);
      out(c, l) = std::sqrt(std::max(psd, 0.0) * static_cast<double>(n_samples) * floor.fs_hz / 2);
    }
  }
  return out;
}

control::Frf estimate_rig_frf(const config::RigConfig& rig, const Eigen::MatrixXd& drive_m,
                              const Eigen::MatrixXd& response_g) {
  control::H1Spec spec;
  spec.inputs = config::channel_names(rig);
  spec.outputs = spec.inputs;
  spec.fs_hz = rig.fs_hz;
  spec.welch = welch_of(rig);
  spec.band_hz = rig.identification.band_hz;
  spec.rig = rig.name;
  return control::estimate_h1(drive_m, response_g, spec);
}

IdentifyResult identify_rig(const config::RigConfig& rig, TablePlayer& player,
                            const StageProgress& progress) {
  IdentifyResult result;
  std::int64_t played = 0;
  result.noise = measure_noise(rig, player, progress, result.outcome, &played);
  if (result.outcome != RunOutcome::Completed) {
    result.interrupted_stage = "noise";
    result.interrupted_samples = played;
    result.interrupted_response_g = result.noise.response_g.topRows(played);
    result.interrupted_actuators = std::move(result.noise.actuators);
    return result;
  }
  result.excitation = control::make_excitation(control::excitation_spec_from_rig(rig));
  PlayResult r =
      player.play(RunKind::Identification, result.excitation.displacement_m, [&](double f) {
        if (progress) progress("excitation", f);
      });
  result.outcome = r.outcome;
  if (result.outcome != RunOutcome::Completed) {
    result.interrupted_stage = "excitation";
    result.interrupted_samples = r.samples_played;
    result.interrupted_response_g = r.response_g.topRows(r.samples_played);
    result.interrupted_actuators = std::move(r.actuators);
    return result;
  }
  result.response_g = std::move(r.response_g);
  result.actuators = std::move(r.actuators);
  result.frf = estimate_rig_frf(rig, result.excitation.displacement_m, result.response_g);
  control::CoherenceGateSpec gate;
  gate.threshold = rig.identification.coherence_min;
  gate.band_hz = rig.identification.band_hz;
  gate.refuse = rig.identification.refuse_low_coherence;
  result.gate = control::check_coherence(result.frf, gate);
  return result;
}

}  // namespace shake::daemon
