// What a job ends with, as types: each worker job returns one of these, and only reply_of()
// turns it into the protocol's reply (daemon/protocol/reply_types.hpp), at the socket.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/jobs/campaign_summary.hpp"
#include "daemon/jobs/friction_job.hpp"
#include "daemon/jobs/open_loop_verdict.hpp"
#include "daemon/protocol/error_code.hpp"
#include "daemon/protocol/reply_envelope.hpp"
#include "daemon/protocol/reply_types.hpp"
#include "daemon/station/play_run.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

struct JobFailed {
  protocol::Error error;
};
struct HydraulicsOnDone {
  double supply_pressure_mpa = 0;
  bool already = false;
  bool low = false;  ///< `hydraulics low`: the low stage, servo off
};
struct HydraulicsOffDone {
  std::optional<std::string> cancelled;  ///< the job it cancelled (e.g. "hydraulics" on)
};
struct IdentifyDone {
  std::size_t lines = 0;
  std::vector<std::string> warnings;
  std::optional<std::string> saved;
};
/// A `play`: completed, or ended early with the samples up to there kept in `response`.
struct PlayDone {
  RunOutcome outcome = RunOutcome::Completed;
  std::int64_t samples = 0;
  std::string response;
};
struct CampaignLevelDone {
  double level = 1.0;
  int table_runs = 0;                    ///< spent at this level
  std::optional<double> worst_rmse_rel;  ///< of its last control run
};
struct CampaignDone {
  CampaignResult result = CampaignResult::Completed;
  std::string out;
  std::size_t iterations = 0;
  std::string summary;
  std::string reason;
  std::optional<double> worst_rmse_rel;
  std::vector<CampaignLevelDone> levels;  ///< campaign --levels only
};
struct ResetDone {
  FaultCode cleared = FaultCode::None;
};
/// `valve`: the station's record of the offset and what it says of the actuator.
struct ValveDone {
  std::string actuator;
  double seconds = 0;
  OpenLoopRecord record;                  ///< the offset (the outcome is the first that failed)
  std::optional<OpenLoopRecord> reverse;  ///< its reversal, when it was played
  /// A stop or abort between the two: the reversal was not played.
  std::optional<OpenLoopRecord::Outcome> cancelled;
  OpenLoopVerdict verdict;  ///< judge_open_loop() of the two
  /// The first that did not complete, else completed.
  [[nodiscard]] OpenLoopRecord::Outcome outcome() const {
    if (record.outcome != OpenLoopRecord::Outcome::Completed) return record.outcome;
    if (cancelled) return *cancelled;
    return reverse ? reverse->outcome : record.outcome;
  }
};
struct ReferenceLoaded {
  std::string source;
  std::vector<std::string> channels;
  std::int64_t samples = 0;
  double fs_hz = 0;
  double duration_s = 0;
  bool conditioned_here = false;
};
struct FrfLoaded {
  std::string path;
  std::size_t lines = 0;
  std::vector<std::string> outputs;
};
struct FrfSaved {
  std::string path;
};
/// `friction`: what the triangles measured (a failure replies as JobFailed).
struct FrictionDone {
  FrictionResult result;
};

using JobResult = std::variant<JobFailed, HydraulicsOnDone, HydraulicsOffDone, IdentifyDone,
                               PlayDone, CampaignDone, ResetDone, ReferenceLoaded, FrfLoaded,
                               FrfSaved, ValveDone, FrictionDone>;

/// The reply's own fields, as the protocol types them (without id, ok and error).
using ReplyBody =
    std::variant<protocol::NoFields, protocol::HydraulicsReply, protocol::IdentifyReply,
                 protocol::PlayReply, protocol::CampaignReply, protocol::ResetReply,
                 protocol::LoadReferenceReply, protocol::LoadFrfReply, protocol::SaveFrfReply,
                 protocol::ValveReply, protocol::FrictionReply>;

/// The error a result replies with, if it is not a success.
std::optional<protocol::Error> error_of(const JobResult& r);
ReplyBody reply_of(const JobResult& r);
/// reply_of() as JSON.
nlohmann::json reply_body(const JobResult& r);
/// The whole reply line to request `id`.
std::string reply_line(const nlohmann::json& id, const JobResult& r);
/// {"ok", "error"?, ...} as `last_job` and the job event show it.
/// What every viewer sees of a finished job (the `job` event, status.last_job): a bad_file
/// error keeps its position and reason, never what the file holds (without_file_content).
nlohmann::json reply_summary(const JobResult& r);
/// A reader's "PATH:LINE:COL: KEY: REASON" with a KEY that is no schema key and every
/// quotation left out.
std::string without_file_content(std::string_view message);

}  // namespace shake::daemon
