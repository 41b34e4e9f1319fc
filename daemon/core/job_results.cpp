#include "daemon/core/job_results.hpp"

#include <algorithm>

#include "daemon/protocol/replies.hpp"

namespace shake::daemon {

using nlohmann::json;
using protocol::Error;
using protocol::ErrorCode;

namespace {

struct ErrorOf {
  std::optional<Error> operator()(const JobFailed& f) const { return f.error; }
  std::optional<Error> operator()(const PlayDone& p) const {
    if (p.outcome == RunOutcome::Completed) return std::nullopt;
    std::string message = std::string("the run ended: ") + run_outcome_name(p.outcome);
    if (!p.response.empty()) message += "; its samples up to the end are in " + p.response;
    return Error{ErrorCode::RunEnded, message};
  }
  std::optional<Error> operator()(const CampaignDone& c) const {
    if (campaign_succeeded(c.result)) return std::nullopt;
    const ErrorCode code = c.result == CampaignResult::Diverged ? ErrorCode::CampaignDiverged
                           : c.result == CampaignResult::Fault  ? ErrorCode::CampaignFault
                           : c.result == CampaignResult::Failed ? ErrorCode::JobFailed
                                                                : ErrorCode::CampaignAborted;
    return Error{code, c.reason.empty() ? campaign_result_name(c.result) : c.reason};
  }
  std::optional<Error> operator()(const ValveDone& v) const {
    using O = OpenLoopRecord::Outcome;
    const O outcome = v.outcome();
    switch (outcome) {
      case O::Completed:
        return std::nullopt;
      case O::Refused:
        return Error{ErrorCode::WrongState,
                     "the servo thread refused it (a fault latched, or the servo neither off nor "
                     "holding): nothing moved"};
      case O::Pending:
        return Error{ErrorCode::RunEnded,
                     "the servo thread did not end the offset in time: aborted (valves ramp to "
                     "null)"};
      default:
        return Error{ErrorCode::RunEnded,
                     std::string("the valve offset ended: ") + open_loop_outcome_name(outcome)};
    }
  }
  template <class T>
  std::optional<Error> operator()(const T&) const {
    return std::nullopt;
  }
};

/// Each result as the reply its command has (hydraulics on and off share one).
struct ToReply {
  ReplyBody operator()(const JobFailed&) const { return protocol::NoFields{}; }
  ReplyBody operator()(const HydraulicsOnDone& h) const {
    protocol::HydraulicsReply r{.hydraulics = h.low ? "low" : "high",
                                .supply_pressure_mpa = h.supply_pressure_mpa};
    if (h.already) r.already = true;
    return r;
  }
  ReplyBody operator()(const HydraulicsOffDone& h) const {
    return protocol::HydraulicsReply{.hydraulics = "off", .cancelled = h.cancelled};
  }
  ReplyBody operator()(const IdentifyDone& i) const {
    return protocol::IdentifyReply{.lines = i.lines, .warnings = i.warnings, .saved = i.saved};
  }
  ReplyBody operator()(const PlayDone& p) const {
    protocol::PlayReply r{.outcome = run_outcome_name(p.outcome), .samples = p.samples};
    if (!p.response.empty()) r.response = p.response;
    return r;
  }
  ReplyBody operator()(const CampaignDone& c) const {
    protocol::CampaignReply r{.result = campaign_result_name(c.result),
                              .out = c.out,
                              .iterations = c.iterations,
                              .summary = c.summary,
                              .worst_rmse_rel = c.worst_rmse_rel};
    if (!c.reason.empty()) r.reason = c.reason;
    if (!c.levels.empty()) {
      r.levels.emplace();
      for (const CampaignLevelDone& l : c.levels) {
        r.levels->push_back({l.level, l.table_runs, l.worst_rmse_rel});
      }
    }
    return r;
  }
  ReplyBody operator()(const ResetDone& r) const {
    return protocol::ResetReply{.state = "idle", .cleared = fault_name(r.cleared)};
  }
  ReplyBody operator()(const ReferenceLoaded& r) const {
    return protocol::LoadReferenceReply{.source = r.source,
                                        .channels = r.channels,
                                        .samples = r.samples,
                                        .fs_hz = r.fs_hz,
                                        .duration_s = r.duration_s,
                                        .conditioned = r.conditioned_here ? "here" : "already"};
  }
  ReplyBody operator()(const FrfLoaded& f) const {
    return protocol::LoadFrfReply{.path = f.path, .lines = f.lines, .outputs = f.outputs};
  }
  ReplyBody operator()(const FrfSaved& f) const { return protocol::SaveFrfReply{f.path}; }
  ReplyBody operator()(const FrictionDone& f) const {
    protocol::FrictionReply r{.coulomb_n = f.result.coulomb_n,
                              .viscous_nspm = f.result.viscous_nspm,
                              .set = friction_set_line(f.result.coulomb_n)};
    for (const ActuatorFriction& a : f.result.actuators) {
      if (!a.fit.ok()) continue;
      r.actuators.push_back({.actuator = a.actuator,
                             .dof = config::dof_name(a.run),
                             .coulomb_n = a.fit.coulomb_n,
                             .viscous_nspm = a.fit.viscous_nspm,
                             .residual_n = a.fit.residual_rms_n});
    }
    return r;
  }
  ReplyBody operator()(const ValveDone& v) const {
    const OpenLoopVerdict& verdict = v.verdict;
    protocol::ValveReply r{.actuator = v.actuator,
                           .offset = v.record.offset,
                           .seconds = v.seconds,
                           .outcome = open_loop_outcome_name(v.outcome())};
    if (v.record.outcome == OpenLoopRecord::Outcome::Refused) return r;  // nothing measured
    r.displacement_change_mm = verdict.displacement_change_m * 1e3;
    r.velocity_mm_s = verdict.velocity_mps * 1e3;
    r.pressure_change_mpa = verdict.pressure_change_pa / 1e6;
    if (v.reverse) {
      r.drift_mm = verdict.drift_m * 1e3;
      r.drift_mpa = verdict.drift_pa / 1e6;
    }
    r.max_internal_pressure_mpa = std::max(v.record.max_internal_pressure_pa,
                                           v.reverse ? v.reverse->max_internal_pressure_pa : 0.0) /
                                  1e6;
    r.moved = verdict.moved;
    r.ended = open_loop_ended_name(v.record.ended != OpenLoopRecord::Ended::Time || !v.reverse
                                       ? v.record.ended
                                       : v.reverse->ended);
    if (!verdict.polarity.empty()) {
      r.polarity = verdict.polarity;
      r.evidence = verdict.evidence;
    }
    return r;
  }
};

}  // namespace

std::optional<Error> error_of(const JobResult& r) {
  return std::visit(ErrorOf{}, r);
}

ReplyBody reply_of(const JobResult& r) {
  return std::visit(ToReply{}, r);
}

json reply_body(const JobResult& r) {
  return std::visit([](const auto& body) { return json(body); }, reply_of(r));
}

std::string reply_line(const json& id, const JobResult& r) {
  const auto e = error_of(r);
  return std::visit(
      [&](const auto& body) {
        return e ? protocol::reply_error(id, *e, body) : protocol::reply_ok(id, body);
      },
      reply_of(r));
}

namespace {

/// `message` with every '...' quotation replaced by '...': a reader's error quotes what it read.
std::string without_quoted_content(std::string_view message) {
  std::string out;
  out.reserve(message.size());
  for (std::size_t i = 0; i < message.size(); ++i) {
    if (message[i] != '\'') {
      out += message[i];
      continue;
    }
    const std::size_t close = message.find('\'', i + 1);
    if (close == std::string_view::npos) {  // an apostrophe, not a quote
      out += message[i];
      continue;
    }
    out += "'...'";
    i = close;
  }
  return out;
}

}  // namespace

std::string without_file_content(std::string_view message) {
  // "PATH[:LINE[:COL]]: [KEY: ]REASON": the position stays; a key that is no schema key (a
  // reader takes a file's first line as its header, and names a column by it) and every
  // quotation go.
  std::size_t at = 0;
  if (!message.empty() && message.front() == '/') {
    const std::size_t end = message.find(": ");
    if (end == std::string_view::npos) return std::string(message);
    at = end + 2;
  }
  std::string out(message.substr(0, at));
  std::string_view rest = message.substr(at);
  const std::size_t key_end = rest.find(": ");
  if (key_end != std::string_view::npos) {
    const std::string_view key = rest.substr(0, key_end);
    const bool schema_key =
        !key.empty() && key.find_first_not_of(
                            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                            "0123456789_.[]") == std::string_view::npos;
    out += schema_key ? std::string(key) : std::string("...");
    out += ": ";
    rest = rest.substr(key_end + 2);
  }
  return out + without_quoted_content(rest);
}

json reply_summary(const JobResult& r) {
  json j = reply_body(r);
  auto e = error_of(r);
  j["ok"] = !e.has_value();
  // The summary goes to every viewer (the `job` event, status.last_job): a file's error says
  // where and why, never what the file holds (a motion user's load-frf of a private file
  // would put its lines before everyone). The requester's own reply keeps the detail.
  if (e && e->code == protocol::ErrorCode::BadFile) e->message = without_file_content(e->message);
  if (e) j["error"] = protocol::error_detail(*e);
  return j;
}

}  // namespace shake::daemon
