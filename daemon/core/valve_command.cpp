// `valve`: commissioning's open-loop valve offset. One actuator's valve at a small command for
// a short time with every other valve at null and the servo loop open, then the servo holds
// where the table is; the reply says whether the actuator extended for a positive command
// (docs/commissioning.md, "Commissioning checklist", step 3).
#include <spdlog/spdlog.h>

#include "config/did_you_mean.hpp"
#include "config/rig_config.hpp"
#include "daemon/core/daemon_core_impl.hpp"
#include "daemon/jobs/open_loop_verdict.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {

using protocol::ErrorCode;

DaemonCore::Impl::Reply DaemonCore::Impl::on(const Caller& c, const protocol::ValveRequest& r) {
  const config::RigConfig& rig = session_.rig();
  const int actuator = rig.actuator_index(r.actuator);
  if (actuator < 0) {
    std::string message = "unknown actuator '" + r.actuator + "'";
    const std::string guess = config::closest_match(r.actuator, config::actuator_names(rig));
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    return protocol::reply_error(c.id, {ErrorCode::BadValue, message});
  }
  // Idle is allowed only at the low stage (servo off); armed, the servo lets go for it.
  if (state() == DaemonState::Idle && session_.hydraulics() != HydraulicsState::Low) {
    return protocol::reply_error(
        c.id, {ErrorCode::WrongState,
               "'valve' needs pressure: hydraulics low (servo off: valve polarity) or hydraulics "
               "on (servo holding)"});
  }
  const double seconds = r.seconds.value_or(protocol::kDefaultOpenLoopSeconds);
  return start(jobs_, JobKind::Valve, c,
               [this, actuator, seconds, name = r.actuator,
                offset = r.offset](const RunTicket& ticket) -> JobResult {
                 spdlog::warn(
                     "valve: {} open loop at {:+.3f}, then reversed, for {:.2f} s, every "
                     "other valve at null",
                     name, offset, seconds);
                 // The offset for half the time, then its reversal (drift cancels in the
                 // difference); offset 0 is one span: the drift at null.
                 const double span = offset == 0.0 ? seconds : 0.5 * seconds;
                 ValveDone done{
                     name,         seconds,      session_.open_loop(actuator, offset, span, ticket),
                     std::nullopt, std::nullopt, {}};
                 if (offset != 0.0 && done.record.outcome == OpenLoopRecord::Outcome::Completed) {
                   if (const auto why = session_.cancellation(ticket)) {
                     done.cancelled = *why == RunOutcome::Aborted
                                          ? OpenLoopRecord::Outcome::Aborted
                                          : OpenLoopRecord::Outcome::Stopped;
                   } else {
                     done.reverse = session_.open_loop(actuator, -offset, span, ticket);
                   }
                 }
                 done.verdict = judge_open_loop(
                     done.record, done.reverse ? &*done.reverse : nullptr, session_.rig().fs_hz);
                 const OpenLoopVerdict& v = done.verdict;
                 spdlog::info(
                     "valve: {} {}: moved {:+.2f} mm ({}), load pressure {:+.2f} MPa, "
                     "polarity {}",
                     name, open_loop_outcome_name(done.outcome()), v.displacement_change_m * 1e3,
                     v.moved, v.pressure_change_pa / 1e6, v.polarity.empty() ? "-" : v.polarity);
                 return done;
               });
}

}  // namespace shake::daemon
