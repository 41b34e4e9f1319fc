// The campaign folder's summary.json (schema shaketable.campaign.v1) as a typed record.
//
// The campaign decides on these types (divergence, convergence, resume); JSON is only how the
// record is written to and read from the folder (to_json / summary_from_json, at the file's
// edge). The field names and meanings are a contract: reports and operators' scripts read them.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/rig_config.hpp"

namespace shake::daemon {

enum class CampaignResult : std::uint8_t {
  Running,
  Completed,
  Converged,
  Diverged,
  Aborted,
  Fault,
  Failed  ///< the job failed (a file could not be written, ...): `reason` says why
};
const char* campaign_result_name(CampaignResult r);
/// Completed and converged campaigns reply ok.
inline bool campaign_succeeded(CampaignResult r) {
  return r == CampaignResult::Completed || r == CampaignResult::Converged;
}

/// The iteration's state at one line (the report's alpha_k and impedance plots).
struct ProbeLine {
  std::complex<double> alpha;
  std::vector<std::complex<double>> impedance_diag;  ///< J_ii, drive unit per g
};

/// One control iteration's metrics, per channel (k = 0 is the response to D0 = J0 R).
struct IterationEntry {
  int k = 0;
  int table_runs = 0;  ///< cumulative, identification excluded
  std::vector<double> rmse_abs_g;
  std::vector<double> rmse_rel;  ///< fraction of the reference RMS, in the control band
  std::vector<double> rmse_abs_g_broadband;
  std::vector<double> rmse_rel_broadband;
  std::vector<double> peak_err_rel;
  std::vector<double> psa_share_outside_10pct;
  double drive_scale = 1.0;
  /// At the probe line after this run: alpha_k, the gain of the step that made this drive
  /// (the learning gain for D0), and the diagonal of J_k+1 (Broyden-updated by this run).
  std::optional<ProbeLine> probe;

  [[nodiscard]] double worst_rmse_rel() const;
  [[nodiscard]] double mean_rmse_rel() const;
};

/// A run that did not complete: its samples up to the end are kept in `file`.
struct InterruptedRun {
  std::string name;     ///< iter_<k>, learn_<k>, noise, identify
  std::string outcome;  ///< stopped | aborted | fault
  std::int64_t samples = 0;
  std::string file;  ///< in the campaign folder
};

/// One level of a campaign with levels (campaign --levels): the reference times `level`.
struct LevelSummary {
  double level = 1.0;
  int table_runs = 0;  ///< spent at this level
  /// Control iterations at this level, table_runs cumulative over the campaign; empty for the
  /// last (full) level, whose entries are the summary's `iterations`.
  std::vector<IterationEntry> iterations;
  std::vector<double> worst_rmse_rel;  ///< per control run at this level (all levels)
};

struct CampaignSummary {
  std::vector<std::string> channels;
  /// Each channel's unit, "g" or "rad/s^2" (a rotation): the unit of its reference, response
  /// and `rmse_abs_g` (named for the translations it was first). Empty in an older folder.
  std::vector<std::string> channel_units;
  double fs_hz = 0;
  config::IterationMethod method = config::IterationMethod::Adaptive;
  /// The method's own gain, the others 0 and left out of summary.json: `gain` (traditional
  /// alpha), `learning_gain` (adaptive), `secant_first_gain` (secant's first step).
  double gain = 0;
  double learning_gain = 0;
  double secant_first_gain = 0;
  std::string frf_source;  ///< identified | file
  std::string frf_path;
  std::string reference_source;
  std::int64_t reference_samples = 0;
  double reference_duration_s = 0;
  int requested_iterations = 0;
  std::array<double, 2> metrics_band_hz{};
  double probe_hz = 0;  ///< the run grid's line nearest iteration.probe_hz (0: not kept)
  std::vector<IterationEntry> iterations;            ///< at full level (the last level)
  std::vector<LevelSummary> levels;                  ///< empty unless the campaign had levels
  std::vector<std::string> identification_warnings;  ///< of the FRF used (identified or file)
  /// What the reference's conditioning and the rig's noise floor warn of
  /// (control/reference/noise_check.hpp).
  std::vector<std::string> reference_warnings;
  /// Per channel: {channel, noise_rms_g, reference_rms_g, floor_rel} of the noise run in the
  /// control band (control/reference/noise_check.hpp); null in folders from before it.
  nlohmann::json noise_floor;
  std::vector<InterruptedRun> interrupted_runs;
  CampaignResult result = CampaignResult::Running;
  std::string reason;
  int resumed = 0;
  /// Where the record came from (provenance.hpp); null in folders from before it.
  nlohmann::json provenance;
};

/// The figure of merit of a method: cumulative table runs (identification excluded) at the first
/// control iteration whose worst channel's rmse_rel is at most `rmse_rel`; none if never.
std::optional<int> table_runs_to(const CampaignSummary& s, double rmse_rel);
/// The thresholds summary.json's `table_runs_to` reports: 10 %, 5 %, 3 %.
inline constexpr std::array<double, 3> kTableRunThresholds{0.10, 0.05, 0.03};

nlohmann::json to_json(const IterationEntry& e);
nlohmann::json to_json(const CampaignSummary& s);
/// Throws config::InputError naming `path` and the key that is missing or wrong.
CampaignSummary summary_from_json(const nlohmann::json& j, const std::string& path);

}  // namespace shake::daemon
