// The events of a job while it works and when it ends: the progress of a run, a run started,
// a control iteration's metrics (the campaign's summary.json entry), the job's end with its
// reply.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

struct ProgressEvent {
  std::string job{};
  std::string stage{};
  double fraction = 0;

  bool operator==(const ProgressEvent&) const = default;
  static constexpr const char* kEvent = "progress";
  static constexpr const char* kTypeName = "ProgressEvent";
  static constexpr auto fields() {
    using enum Presence;
    using E = ProgressEvent;
    return std::tuple{
        field("job", &E::job, Required, "the job (as `status` names it)"),
        field("stage", &E::stage, Required, "noise, excitation, iter_<k>, learn_<k> or play"),
        field("fraction", &E::fraction, Required, "of the stage's run played, 0 to 1")};
  }
};

struct RunEvent {
  std::string job{};
  std::string kind{};
  int k = 0;

  bool operator==(const RunEvent&) const = default;
  static constexpr const char* kEvent = "run";
  static constexpr const char* kTypeName = "RunEvent";
  static constexpr auto fields() {
    using enum Presence;
    using E = RunEvent;
    return std::tuple{field("job", &E::job, Required, "the job"),
                      field("kind", &E::kind, Required, "control or learning"),
                      field("k", &E::k, Required, "the iteration the run belongs to")};
  }
};

/// The iteration's state at the probe line, as summary.json keeps it.
struct IterationProbe {
  std::array<double, 2> alpha{};
  std::vector<std::array<double, 2>> impedance_diag{};

  bool operator==(const IterationProbe&) const = default;
  static constexpr const char* kTypeName = "IterationProbe";
  static constexpr auto fields() {
    using enum Presence;
    using P = IterationProbe;
    return std::tuple{field("alpha", &P::alpha, Required,
                            "alpha_k, the gain of the step that made this drive, as [re, im]"),
                      field("impedance_diag", &P::impedance_diag, Required,
                            "the diagonal of J_k+1 per channel, drive unit per g, each [re, im]")};
  }
};

/// One control iteration done: the entry summary.json gets (same names), with the job, and the
/// level during a campaign with levels.
struct IterationEvent {
  std::string job{};
  int k = 0;
  int table_runs = 0;
  std::vector<double> rmse_abs_g{};
  std::vector<double> rmse_rel{};
  std::vector<double> rmse_abs_g_broadband{};
  std::vector<double> rmse_rel_broadband{};
  std::vector<double> peak_err_rel{};
  std::vector<double> psa_share_outside_10pct{};
  double drive_scale = 1.0;
  std::optional<IterationProbe> probe{};
  std::optional<double> level{};

  bool operator==(const IterationEvent&) const = default;
  static constexpr const char* kEvent = "iteration";
  static constexpr const char* kTypeName = "IterationEvent";
  static constexpr auto fields() {
    using enum Presence;
    using E = IterationEvent;
    return std::tuple{
        field("job", &E::job, Required, "the job: campaign or iterate"),
        field("k", &E::k, Required, "the control iteration (0: the response to D0)"),
        field("table_runs", &E::table_runs, Required, "table runs so far, identification excluded"),
        field("rmse_abs_g", &E::rmse_abs_g, Required, "per channel, in the control band, in g"),
        field("rmse_rel", &E::rmse_rel, Required,
              "per channel, a fraction of the reference's RMS in the control band"),
        field("rmse_abs_g_broadband", &E::rmse_abs_g_broadband, Always,
              "per channel, of the raw response, in g"),
        field("rmse_rel_broadband", &E::rmse_rel_broadband, Always,
              "per channel, of the raw response, relative"),
        field("peak_err_rel", &E::peak_err_rel, Always,
              "per channel, the raw response's peak against the reference's, relative"),
        field("psa_share_outside_10pct", &E::psa_share_outside_10pct, Always,
              "per channel, the share (0 to 1) of the response spectrum more than 10 % off the "
              "reference's"),
        field("drive_scale", &E::drive_scale, Always,
              "the scale the drive was played at (below 1 only with iteration.scale_to_limits)"),
        field("probe", &E::probe, Optional, "the iteration at the probe line, when it is kept"),
        field("level", &E::level, Optional, "the level, in a campaign with levels")};
  }
};

/// A job ended (and `status`'s `last_job`, the last of these).
struct JobEvent {
  std::string job{};
  json reply{};

  bool operator==(const JobEvent&) const = default;
  static constexpr const char* kEvent = "job";
  static constexpr const char* kTypeName = "JobEvent";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{
        field("job", &JobEvent::job, Required, "the job that ended"),
        field("reply", &JobEvent::reply, Required,
              "its reply without `id`: `ok`, `error` when it failed, and the fields of its "
              "command's reply (Replies, above)")};
  }
};

}  // namespace shake::protocol
