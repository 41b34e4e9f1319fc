// A campaign: reference -> FRF (identified on the rig, or from a file) -> N drive iterations,
// written into a campaign folder (a contract: tests and reports read it).
//
//   summary.json         shaketable.campaign.v1: channels, fs, method, gains, FRF source, one
//                        entry per control iteration (k = 0 is the response to D0 = J0 R) with
//                        cumulative table runs, RMSE (abs g, rel fraction), peak error; result
//   reference.h5, noise.h5, identify.h5 (identified FRF only), iter_<k>.h5 (control runs),
//   learn_<k>.h5 (adaptive learning runs), <run>_<outcome>.h5 (a run that was stopped,
//   aborted or faulted: its samples up to the end, listed in summary.json's
//   interrupted_runs): the signals of each run, HDF5 (daemon/jobs/run_files.hpp)
//   frf.csv              the Welch-grid FRF used (identified, or a copy of the file given)
//   campaign.json        what was asked (for --resume);  state.h5  the iterator state, HDF5
//   (control/iterate/state_hdf5.hpp; level<i>_state.h5: a lower level's, campaign --levels;
//   state.bin: an earlier version's, still resumed)
// Every file is written atomically after its run, so a SIGKILL loses at most the run in
// progress; resume() continues from the last completed run.
#pragma once

#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "config/rig_config.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/reference/reference.hpp"
#include "daemon/jobs/campaign_summary.hpp"
#include "daemon/jobs/table_player.hpp"

namespace shake::daemon {

struct CampaignSpec {
  std::string out_dir;                  ///< absolute path of the campaign folder
  control::Reference reference;         ///< conditioned, padded, at the rig's fs (g)
  std::string reference_source;         ///< where it came from (file or "synthetic")
  std::optional<std::string> frf_path;  ///< use this FRF instead of identifying
  std::optional<std::string> save_frf;  ///< also write the identified FRF here
  config::IterationMethod method = config::IterationMethod::Adaptive;
  int iterations = 5;                   ///< control iterations after D0 (k = 0..N)
  std::optional<double> gain;           ///< traditional alpha (default: config)
  std::optional<double> learning_gain;  ///< adaptive learning gain (default: config)
  /// Level-up (campaign --levels): the reference times each level in turn, increasing in
  /// (0, 1], full level last (appended when missing); empty: full level only. Each level plays
  /// its first run and `iterations` more; the next level starts from the drive and model
  /// the one below ended with (DriveIterator::carry_from). Lower levels' runs are written as
  /// level<i>_iter_<k>_*.csv, the full level's under the usual names.
  std::vector<double> levels;
  std::string started_by;  ///< the user who asked for it (summary.json's provenance)
  /// How the reference was conditioned (rig_inputs.hpp) and what that warned of: kept in
  /// summary.json (provenance.reference, reference_warnings).
  nlohmann::json reference_conditioning;
  std::vector<std::string> reference_warnings;
};

/// The levels a campaign plays: spec.levels checked (throws std::invalid_argument naming the
/// bad value) with 1 appended if missing, or {1} without levels.
std::vector<double> campaign_levels(const std::vector<double>& levels);
/// The levels of `campaign --levels 0.25,0.5,1` as given (comma-separated numbers), checked as
/// campaign_levels does; throws std::invalid_argument naming the item that is wrong.
std::vector<double> parse_campaign_levels(const std::string& text);

/// Events while a campaign runs: {"stage": ...} progress, {"iteration": k, ...} results.
using CampaignEvents = std::function<void(const std::string& kind, nlohmann::json body)>;

struct CampaignOutcome {
  CampaignResult result = CampaignResult::Running;
  std::string reason;  ///< for anything but completed/converged
  std::string out_dir;
  CampaignSummary summary;
  control::Reference reference;  ///< what the campaign played (read back from the folder on resume)
  std::string reference_source;
};

/// Thrown by run() and resume() before anything plays when the campaign could not store its
/// files (cannot_store in campaign.cpp): the folder, the FRF's folder, the free space.
struct CampaignCannotStore : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Campaign {
 public:
  Campaign(const config::RigConfig& rig, TablePlayer& player, CampaignEvents events = {});

  /// A new campaign into spec.out_dir (created; must not hold a campaign already).
  CampaignOutcome run(const CampaignSpec& spec);
  /// Continues the campaign in `out_dir` from its last completed run.
  CampaignOutcome resume(const std::string& out_dir);

 private:
  struct Context;
  struct Level;
  CampaignOutcome run_in(Context& ctx, const CampaignSpec& spec);
  CampaignOutcome resume_in(Context& ctx, const std::string& out_dir);
  /// Runs `body`; when it throws after a summary was written, the summary says `failed`.
  static CampaignOutcome guarded(Context& ctx, const std::function<CampaignOutcome()>& body);
  CampaignOutcome iterate(Context& ctx);
  /// The reference against the noise run, per channel: summary.json's noise_floor, and a
  /// warning for each channel the noise alone keeps above kNoiseWarnShare.
  void check_noise_floor(Context& ctx);
  /// Plays one level to its end: an outcome when the campaign ends there (the last level, or
  /// a divergence, stop or fault), nothing when the next level is due.
  std::optional<CampaignOutcome> iterate_level(Context& ctx, control::iterate::DriveIterator& it,
                                               const Level& level);
  /// Ends the campaign with `result` (summary written); the outcome to return.
  CampaignOutcome finish(Context& ctx, CampaignResult result, std::string reason) const;
  /// Throws, naming `source` and both channel lists, unless `channels` are the rig's.
  void require_rig_channels(const std::vector<std::string>& channels,
                            const std::string& source) const;

  const config::RigConfig& rig_;
  TablePlayer& player_;
  CampaignEvents events_;
};

}  // namespace shake::daemon
