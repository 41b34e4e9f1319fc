#include "daemon/jobs/campaign.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "config/diagnostic.hpp"
#include "control/identify/coherence_gate.hpp"
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_interpolate.hpp"
#include "control/identify/impedance.hpp"
#include "control/io/text_file.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/metrics/run_metrics.hpp"
#include "control/reference/noise_check.hpp"
#include "daemon/jobs/atomic_file.hpp"
#include "daemon/jobs/campaign_probe.hpp"
#include "daemon/jobs/campaign_record.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/provenance.hpp"
#include "daemon/jobs/run_files.hpp"
#include "daemon/jobs/write_check.hpp"

namespace shake::daemon {

namespace fs = std::filesystem;
using nlohmann::json;

void Campaign::require_rig_channels(const std::vector<std::string>& channels,
                                    const std::string& source) const {
  if (channels != config::channel_names(rig_)) {
    throw std::runtime_error(source + ": its channels " + config::name_list(channels) +
                             " do not match the rig's " +
                             config::name_list(config::channel_names(rig_)));
  }
}

namespace {

// A control run whose mean relative RMSE exceeds this multiple of D0's is divergence: stop
// before the drive grows into the limits.
constexpr double kDivergenceFactor = 5.0;

CampaignResult result_of(RunOutcome o) {
  return o == RunOutcome::Faulted ? CampaignResult::Fault : CampaignResult::Aborted;
}

}  // namespace

struct Campaign::Context {
  CampaignSpec spec;
  config::RigConfig rig;  ///< with the campaign's method and gains
  control::Frf frf;
  control::NoiseFloor noise;
  CampaignSummary summary;
  std::string path(const std::string& name) const {
    return (fs::path(spec.out_dir) / name).string();
  }
  void write_summary() {
    write_file_atomically(path("summary.json"), to_json(summary).dump(2) + "\n");
    summary_written = true;
  }
  bool summary_written = false;  ///< a summary.json of this campaign is on disk
  /// What every run file of the campaign keeps besides its channels: the provenance on its
  /// root, and `rec` of the run (its first `samples`; -1: all).
  [[nodiscard]] RunFileExtras extras(const ActuatorRecord& rec, std::int64_t samples = -1) const {
    RunFileExtras e;
    e.attributes = provenance_attributes(summary.provenance);
    e.actuator_names = config::actuator_names(rig);
    e.actuators = &rec;
    e.samples = samples;
    return e;
  }
  /// Keeps the samples of a run that did not complete, and lists it in the summary.
  void keep_interrupted(const std::string& name, RunOutcome outcome, std::int64_t samples,
                        const Eigen::MatrixXd& response_g, const ActuatorRecord& actuators) {
    if (samples <= 0) return;
    const std::string outcome_name = run_outcome_name(outcome);
    const std::string file = run_file_name(name + "_" + outcome_name);
    write_run_file(path(file), name + "_" + outcome_name, config::channel_names(rig), rig.fs_hz, {},
                   Samples::Float32, response_g.topRows(samples), Samples::Float32,
                   extras(actuators, samples));
    summary.interrupted_runs.push_back({name, outcome_name, samples, file});
  }
};

Campaign::Campaign(const config::RigConfig& rig, TablePlayer& player, CampaignEvents events)
    : rig_(rig), player_(player), events_(std::move(events)) {}

namespace {

config::RigConfig with_campaign_settings(config::RigConfig rig, const CampaignSpec& s) {
  rig.iteration.method = s.method;
  if (s.gain) rig.iteration.gain = *s.gain;
  if (s.learning_gain) rig.iteration.learning_gain = *s.learning_gain;
  return rig;
}

CampaignSummary new_summary(const config::RigConfig& rig, const CampaignSpec& s,
                            const std::string& frf_source, const std::string& frf_path) {
  CampaignSummary out;
  out.channels = config::channel_names(rig);
  for (const auto& c : rig.channels) out.channel_units.emplace_back(config::channel_unit(c.dof));
  out.fs_hz = rig.fs_hz;
  out.method = s.method;
  out.gain = rig.iteration.gain;
  out.learning_gain = rig.iteration.learning_gain;
  out.secant_first_gain = rig.iteration.secant_first_gain;
  out.frf_source = frf_source;
  out.frf_path = frf_path;
  out.reference_source = s.reference_source;
  out.reference_samples = s.reference.g.rows();
  out.reference_duration_s = s.reference.duration_s();
  out.requested_iterations = s.iterations;
  out.metrics_band_hz = rig.iteration.band_hz;
  out.probe_hz = probe_line_hz(rig, s.reference.g.rows());
  out.provenance = provenance_now(rig, s.started_by);
  out.provenance["reference"] = {{"source", s.reference_source},
                                 {"conditioning", s.reference_conditioning}};
  out.reference_warnings = s.reference_warnings;
  return out;
}

/// The FRF a campaign iterates with, for the record: where from, what it covers, and how well
/// its coherence holds (the gate's findings: the same for a file as for an identification).
nlohmann::json frf_record(const control::Frf& frf, const std::string& source,
                          const std::string& path, const std::vector<std::string>& findings) {
  double lowest = 1.0;
  for (Eigen::Index l = 0; l < frf.f_hz.size(); ++l) {
    if (frf.f_hz(l) < frf.band_hz[0] || frf.f_hz(l) > frf.band_hz[1]) continue;
    lowest = std::min(lowest, frf.coherence.col(l).minCoeff());
  }
  return {{"source", source},
          {"path", path},
          {"rig", frf.rig},
          {"fs_hz", frf.fs_hz},
          {"segment", frf.segment},
          {"band_hz", frf.band_hz},
          {"lowest_coherence_in_band", lowest},
          {"coherence_warnings", findings}};
}

/// The gate's findings on an FRF from a file, as identification would have found them.
std::vector<std::string> coherence_findings(const control::Frf& frf, const config::RigConfig& rig) {
  control::CoherenceGateSpec gate;
  gate.threshold = rig.identification.coherence_min;
  gate.band_hz = rig.identification.band_hz;
  gate.refuse = false;
  return control::check_coherence(frf, gate).findings;
}

/// Campaign runs' file names: level<i>_ before those of a lower level.
std::string level_prefix(std::size_t index, bool last) {
  return last ? std::string() : "level" + std::to_string(index) + "_";
}

/// The iterator state of a level: state.h5 for the full level, level<i>_state.h5 below it
/// (state.bin, level<i>_state.bin: a folder of an earlier version, still resumed).
std::string state_file_name(std::size_t index, bool last) {
  return level_prefix(index, last) + "state.h5";
}
std::string legacy_state_file_name(std::size_t index, bool last) {
  return level_prefix(index, last) + "state.bin";
}

IterationEntry entry_of(int k, int table_runs, double drive_scale,
                        const control::metrics::RunMetrics& m) {
  IterationEntry e;
  e.k = k;
  e.table_runs = table_runs;
  e.drive_scale = drive_scale;
  for (const auto& c : m.channels) {
    e.rmse_abs_g.push_back(c.error.rmse_abs);
    e.rmse_rel.push_back(c.error.rmse_rel);
    e.rmse_abs_g_broadband.push_back(c.error_broadband.rmse_abs);
    e.rmse_rel_broadband.push_back(c.error_broadband.rmse_rel);
    e.peak_err_rel.push_back(c.error_broadband.peak_error_rel);
    e.psa_share_outside_10pct.push_back(c.spectrum_share_outside);
  }
  return e;
}

}  // namespace

std::vector<double> campaign_levels(const std::vector<double>& levels) {
  std::vector<double> out;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const double l = levels[i];
    if (!std::isfinite(l) || l <= 0.0 || l > 1.0 || (i > 0 && l <= levels[i - 1])) {
      throw std::invalid_argument("campaign levels: " + std::to_string(l) + " at position " +
                                  std::to_string(i + 1) +
                                  ": levels must increase within (0, 1], full level last");
    }
    out.push_back(l);
  }
  if (out.empty() || out.back() < 1.0) out.push_back(1.0);
  return out;
}

std::vector<double> parse_campaign_levels(const std::string& text) {
  std::vector<double> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" ", used) != std::string::npos) {
      throw std::invalid_argument("campaign levels: '" + item +
                                  "' is not a number (give e.g. "
                                  "0.25,0.5,1)");
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  campaign_levels(out);
  return out;
}

CampaignOutcome Campaign::finish(Context& ctx, CampaignResult result, std::string reason) const {
  ctx.summary.result = result;
  ctx.summary.reason = std::move(reason);
  ctx.write_summary();
  return {
      result,
      ctx.summary.reason,
      ctx.spec.out_dir,
      ctx.summary,
      ctx.spec.reference,
      ctx.spec.reference_source.empty() ? ctx.summary.reference_source : ctx.spec.reference_source};
}

namespace {

/// What keeps a campaign from storing its files: the folder (and the FRF's) not writable with
/// the job's rights, or too little room for its runs. Checked before anything plays.
std::optional<std::string> cannot_store(const config::RigConfig& rig, const CampaignSpec& spec,
                                        std::int64_t reference_samples, std::size_t levels,
                                        bool identifies) {
  if (auto e = cannot_write_in(spec.out_dir)) return e;
  if (spec.save_frf) {
    const std::string dir = fs::path(*spec.save_frf).parent_path().string();
    if (auto e = cannot_write_in(dir.empty() ? "." : dir)) {
      return "save_frf " + *spec.save_frf + ": " + *e;
    }
  }
  return short_of_space(spec.out_dir, campaign_bytes_needed(rig, reference_samples, spec.iterations,
                                                            levels, identifies));
}

}  // namespace

CampaignOutcome Campaign::guarded(Context& ctx, const std::function<CampaignOutcome()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    // A summary on disk never stays `running` after the job failed: it says why.
    if (ctx.summary_written) {
      ctx.summary.result = CampaignResult::Failed;
      ctx.summary.reason = e.what();
      try {
        ctx.write_summary();
      } catch (const std::exception& again) {
        spdlog::error("campaign {}: summary.json not updated after the failure: {}",
                      ctx.spec.out_dir, again.what());
      }
    }
    throw;
  }
}

CampaignOutcome Campaign::run(const CampaignSpec& spec) {
  Context ctx;
  return guarded(ctx, [&] { return run_in(ctx, spec); });
}

CampaignOutcome Campaign::run_in(Context& ctx, const CampaignSpec& spec) {
  ctx.spec = spec;
  ctx.rig = with_campaign_settings(rig_, spec);
  const std::vector<double> levels = campaign_levels(spec.levels);  // before anything is made
  fs::create_directories(spec.out_dir);
  if (fs::exists(ctx.path("summary.json"))) {
    throw std::runtime_error(spec.out_dir +
                             " already holds a campaign (summary.json): use a new "
                             "folder, or --resume to continue it");
  }
  require_rig_channels(spec.reference.channels, spec.reference_source);
  if (auto why =
          cannot_store(ctx.rig, spec, spec.reference.g.rows(), levels.size(), !spec.frf_path)) {
    throw CampaignCannotStore(*why + ": nothing was played");
  }
  write_file_atomically(ctx.path("campaign.json"), spec_to_json(spec).dump(2) + "\n");
  if (!rig_.source_text.empty()) write_file_atomically(ctx.path(kConfigCopy), rig_.source_text);
  write_reference_file(ctx.path("reference.h5"), spec.reference);

  const auto stage = [&](const std::string& name, double f) {
    if (events_) events_("progress", {{"stage", name}, {"fraction", f}});
  };
  const auto channels = config::channel_names(rig_);
  if (spec.frf_path) {
    ctx.frf = control::load_frf_csv(*spec.frf_path);
    control::require_frf_fits_rig(ctx.frf, rig_, *spec.frf_path);
    ctx.summary = new_summary(ctx.rig, spec, "file", fs::absolute(*spec.frf_path).string());
    ctx.summary.identification_warnings = coherence_findings(ctx.frf, rig_);
    for (const auto& w : ctx.summary.identification_warnings) {
      spdlog::warn("campaign {}: FRF {}: {}", spec.out_dir, *spec.frf_path, w);
    }
    ctx.summary.provenance["frf"] =
        frf_record(ctx.frf, "file", ctx.summary.frf_path, ctx.summary.identification_warnings);
    if (!spec.levels.empty()) {
      for (double l : levels) ctx.summary.levels.push_back(LevelSummary{l, 0, {}, {}});
    }
    ctx.write_summary();
    RunOutcome outcome = RunOutcome::Pending;
    std::int64_t played = 0;
    NoiseRun noise = measure_noise(rig_, player_, stage, outcome, &played);
    if (outcome != RunOutcome::Completed) {
      ctx.keep_interrupted("noise", outcome, played, noise.response_g, noise.actuators);
      return finish(ctx, result_of(outcome), "noise run ended early");
    }
    write_run_file(ctx.path("noise.h5"), "noise", channels, rig_.fs_hz, {}, Samples::Float32,
                   noise.response_g, Samples::Exact, ctx.extras(noise.actuators));
    ctx.noise = noise.floor;
  } else {
    ctx.summary = new_summary(ctx.rig, spec, "identified", ctx.path("frf.csv"));
    if (!spec.levels.empty()) {
      for (double l : levels) ctx.summary.levels.push_back(LevelSummary{l, 0, {}, {}});
    }
    ctx.write_summary();
    IdentifyResult id = identify_rig(rig_, player_, stage);
    if (id.outcome != RunOutcome::Completed) {
      ctx.keep_interrupted(id.interrupted_stage == "noise" ? "noise" : "identify", id.outcome,
                           id.interrupted_samples, id.interrupted_response_g,
                           id.interrupted_actuators);
      return finish(ctx, result_of(id.outcome), "identification ended early");
    }
    if (!id.gate.passed) return finish(ctx, CampaignResult::Fault, id.gate.message());
    // The FRF's record first: every run file carries the provenance of the whole campaign.
    ctx.summary.provenance["frf"] =
        frf_record(id.frf, "identified", ctx.path("frf.csv"), id.gate.findings);
    write_run_file(ctx.path("noise.h5"), "noise", channels, rig_.fs_hz, {}, Samples::Float32,
                   id.noise.response_g, Samples::Exact, ctx.extras(id.noise.actuators));
    // The random excitation is not played again: 32-bit floats (its DAC is 16-bit).
    write_run_file(ctx.path("identify.h5"), "identify", channels, rig_.fs_hz,
                   id.excitation.displacement_m, Samples::Float32, id.response_g, Samples::Float32,
                   ctx.extras(id.actuators));
    ctx.frf = std::move(id.frf);
    ctx.noise = std::move(id.noise.floor);
    ctx.summary.identification_warnings = id.gate.findings;
    for (const auto& w : id.gate.findings) spdlog::warn("campaign {}: {}", spec.out_dir, w);
    if (spec.save_frf) control::save_frf_csv(*spec.save_frf, ctx.frf);
  }
  control::save_frf_csv(ctx.path("frf.csv"), ctx.frf);  // atomically
  check_noise_floor(ctx);
  return iterate(ctx);
}

void Campaign::check_noise_floor(Context& ctx) {
  const auto channels =
      control::noise_against_reference(ctx.noise, ctx.spec.reference, ctx.rig.iteration.band_hz);
  json floor = json::array();
  for (const auto& c : channels) {
    floor.push_back({{"channel", c.channel},
                     {"noise_rms_g", c.noise_rms_g},
                     {"reference_rms_g", c.reference_rms_g},
                     {"floor_rel", c.reference_rms_g > 0.0 ? json(c.floor_rel()) : json(nullptr)}});
  }
  ctx.summary.noise_floor = floor;
  for (const auto& w : control::noise_warnings(channels, control::kNoiseWarnShare)) {
    spdlog::warn("campaign {}: {}", ctx.spec.out_dir, w);
    ctx.summary.reference_warnings.push_back(w);
    if (events_) events_("warning", {{"text", w}});
  }
  ctx.write_summary();
}

CampaignOutcome Campaign::resume(const std::string& out_dir) {
  Context ctx;
  return guarded(ctx, [&] { return resume_in(ctx, out_dir); });
}

CampaignOutcome Campaign::resume_in(Context& ctx, const std::string& out_dir) {
  const fs::path dir(out_dir);
  if (!fs::exists(dir / "campaign.json") || !fs::exists(dir / "summary.json")) {
    throw std::runtime_error(out_dir +
                             " holds no campaign to resume (campaign.json, "
                             "summary.json)");
  }
  ctx.spec = spec_from_json(read_json_file((dir / "campaign.json").string()), out_dir);
  ctx.rig = with_campaign_settings(rig_, ctx.spec);
  const std::string summary_path = (dir / "summary.json").string();
  ctx.summary = summary_from_json(read_json_file(summary_path), summary_path);
  if (!fs::exists(dir / "frf.csv") || !fs::exists(dir / "noise.h5")) {
    throw std::runtime_error(out_dir +
                             ": the campaign died before its FRF was complete; start "
                             "a new one");
  }
  ctx.spec.reference = read_reference_file((dir / "reference.h5").string());
  require_rig_channels(ctx.spec.reference.channels, (dir / "reference.h5").string());
  require_summary_fits(ctx.summary, ctx.rig, ctx.spec, ctx.spec.reference.g.rows(), summary_path);
  ctx.frf = control::load_frf_csv((dir / "frf.csv").string());
  control::require_frf_fits_rig(ctx.frf, rig_, (dir / "frf.csv").string());
  const Eigen::MatrixXd quiet = read_run_signal((dir / "noise.h5").string(), "response",
                                                config::channel_names(rig_), rig_.fs_hz);
  ctx.noise = noise_floor_of(rig_, quiet);
  if (campaign_succeeded(ctx.summary.result)) {
    // Nothing left to play: the folder stays as it is (`resumed` counts resumes that ran).
    spdlog::info("campaign {}: {} already, nothing to resume", out_dir,
                 campaign_result_name(ctx.summary.result));
    return {ctx.summary.result,          "", out_dir, ctx.summary, ctx.spec.reference,
            ctx.summary.reference_source};
  }
  if (auto why = cannot_store(ctx.rig, ctx.spec, ctx.spec.reference.g.rows(),
                              campaign_levels(ctx.spec.levels).size(), false)) {
    throw CampaignCannotStore(*why + ": nothing was played");
  }
  ctx.summary.result = CampaignResult::Running;
  ctx.summary.reason.clear();
  ctx.summary.resumed += 1;
  return iterate(ctx);
}

struct Campaign::Level {
  std::size_t index = 0;
  double level = 1.0;
  bool last = true;
  int runs_before = 0;  ///< table runs of the lower levels
};

CampaignOutcome Campaign::iterate(Context& ctx) {
  const auto& ref = ctx.spec.reference;
  const Eigen::Index n = ref.g.rows();
  const double fs_hz = ctx.rig.fs_hz;
  const control::LineMatrices h_run = control::interpolate_frf(ctx.frf, n, fs_hz);
  const control::LineMatrices j0 = control::regularised_inverse(
      h_run, ctx.rig.identification.rcond, ctx.rig.iteration.band_hz, control::run_grid(n, fs_hz));
  const control::Spectra noise = noise_spectrum_for_run(ctx.noise, n);
  const std::vector<double> levels = campaign_levels(ctx.spec.levels);
  std::unique_ptr<control::iterate::DriveIterator> lower;
  Level level;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    level.index = i;
    level.level = levels[i];
    level.last = i + 1 == levels.size();
    auto it = std::make_unique<control::iterate::DriveIterator>(
        ctx.rig, control::TimeSignals(levels[i] * ref.g), j0, noise);
    // Resume: a level that saved its state goes on from it (a finished lower level plays
    // nothing more); a level that had not yet saved starts from the one below.
    const std::string state = ctx.path(state_file_name(i, level.last));
    const std::string legacy = ctx.path(legacy_state_file_name(i, level.last));
    if (fs::exists(state)) {
      const control::FileSeal seal = file_seal();
      it->load_state(state, &seal);
    } else if (fs::exists(legacy)) {  // an earlier version's binary state: its checksum holds it
      it->load_state(legacy);
    } else if (lower) {
      it->carry_from(*lower, levels[i] / levels[i - 1]);
    }
    if (auto end = iterate_level(ctx, *it, level)) return *end;
    level.runs_before += it->table_runs();
    lower = std::move(it);
  }
  return finish(ctx, CampaignResult::Completed, "");
}

std::optional<CampaignOutcome> Campaign::iterate_level(Context& ctx,
                                                       control::iterate::DriveIterator& it,
                                                       const Level& level) {
  const control::TimeSignals ref_g = level.level * ctx.spec.reference.g;
  const Eigen::Index n = ref_g.rows();
  const double fs_hz = ctx.rig.fs_hz;
  LevelSummary* level_summary =
      ctx.summary.levels.empty() ? nullptr : &ctx.summary.levels.at(level.index);
  std::vector<IterationEntry>& iters =
      level.last ? ctx.summary.iterations : level_summary->iterations;
  const std::string prefix = level_prefix(level.index, level.last);

  // Entries of control runs the state does not hold (killed between summary and state) go.
  {
    const int recorded =
        it.next_kind() == control::RunKind::Control ? it.iteration() : it.iteration() + 1;
    std::erase_if(iters, [&](const IterationEntry& e) { return e.k >= recorded; });
    if (level_summary != nullptr) {
      auto& worst = level_summary->worst_rmse_rel;
      worst.resize(std::min(worst.size(), static_cast<std::size_t>(recorded)));
      level_summary->table_runs = it.table_runs();
    }
  }

  const std::vector<std::string> channels = config::channel_names(ctx.rig);
  for (;;) {
    const bool control_run = it.next_kind() == control::RunKind::Control;
    // A learning run k only serves control run k + 1: none after the last control run.
    const int leads_to = control_run ? it.iteration() : it.iteration() + 1;
    if (leads_to > ctx.spec.iterations) {
      if (!level.last) return std::nullopt;
      return finish(ctx, CampaignResult::Completed, "");
    }
    const control::iterate::RunPlan& plan = it.next_run();
    const int k = plan.iteration;
    if (plan.refused) {
      const bool worse =
          iters.size() >= 2 && iters.back().mean_rmse_rel() > iters.front().mean_rmse_rel();
      return finish(ctx, worse ? CampaignResult::Diverged : CampaignResult::Aborted, plan.refusal);
    }
    const std::string name = prefix + (control_run ? "iter_" : "learn_") + std::to_string(k);
    if (events_) events_("run", {{"kind", control_run ? "control" : "learning"}, {"k", k}});
    const PlayResult r = player_.play(
        plan.kind, plan.drive,
        [&](double f) {
          if (events_) events_("progress", {{"stage", name}, {"fraction", f}});
        },
        control_run ? &ref_g : nullptr);
    if (r.outcome != RunOutcome::Completed) {
      ctx.keep_interrupted(name, r.outcome, r.samples_played, r.response_g, r.actuators);
      return finish(ctx, result_of(r.outcome),
                    std::string("run ") + name + " " + run_outcome_name(r.outcome));
    }
    // A control drive is exact (`play` plays the last one again); a learning drive is not
    // played again.
    write_run_file(ctx.path(run_file_name(name)), name, channels, fs_hz, plan.drive,
                   control_run ? Samples::Exact : Samples::Float32, r.response_g, Samples::Float32,
                   ctx.extras(r.actuators));
    it.record_response(r.response_g);
    if (level_summary != nullptr) level_summary->table_runs = it.table_runs();

    if (control_run) {
      control::metrics::MetricsSettings settings;
      settings.band_hz = ctx.rig.iteration.band_hz;
      const auto m = control::metrics::evaluate_run(ref_g, r.response_g, fs_hz, settings);
      iters.push_back(entry_of(k, level.runs_before + it.table_runs(), plan.scale, m));
      iters.back().probe = probe_of(it.core(), ctx.rig, n);
      if (level_summary != nullptr) {
        level_summary->worst_rmse_rel.push_back(iters.back().worst_rmse_rel());
      }
      ctx.write_summary();
      if (events_) {
        json body = to_json(iters.back());
        if (level_summary != nullptr) body["level"] = level.level;
        events_("iteration", body);
      }
    }
    const control::FileSeal seal = file_seal();
    it.save_state(ctx.path(state_file_name(level.index, level.last)), &seal);

    if (control_run && iters.size() >= 2 &&
        iters.back().mean_rmse_rel() > kDivergenceFactor * iters.front().mean_rmse_rel()) {
      return finish(ctx, CampaignResult::Diverged,
                    "relative RMSE grew more than " + std::to_string(kDivergenceFactor) +
                        " times that of D0");
    }
    if (control_run) {
      const auto& core = it.core();
      bool all_frozen = (core.active() > 0).any();
      for (Eigen::Index l = 0; l < core.active().size(); ++l) {
        if (core.active()(l) && !core.frozen()(l)) all_frozen = false;
      }
      if (all_frozen) {
        if (!level.last) return std::nullopt;
        return finish(ctx, CampaignResult::Converged, "");
      }
    }
  }
}

}  // namespace shake::daemon
