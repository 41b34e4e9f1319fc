#include "daemon/shakectl/reply_views.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "control/io/text_file.hpp"
#include "daemon/protocol/error_code.hpp"
#include "daemon/protocol/reply_types.hpp"
#include "daemon/shakectl/number_format.hpp"

namespace shake::daemon::shakectl {
namespace {

using nlohmann::json;
using protocol::Command;
using protocol::ReplyOf;

std::string scalar(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

/// What is loaded, in words (not the reply's JSON): its source and size.
std::string loaded(const std::optional<protocol::CurrentReference>& r) {
  if (!r) return "none";
  char size[96];
  std::snprintf(size, sizeof size, ", %lld samples (%.3f s)", static_cast<long long>(r->samples),
                r->duration_s);
  return r->source + size;
}
std::string loaded(const std::optional<protocol::CurrentFrf>& f) {
  return f ? f->source + ", " + std::to_string(f->lines) + " lines" : "none";
}
std::string loaded(const std::optional<protocol::CurrentDrive>& d) {
  return d ? d->source : "none";
}

void print_status(const ReplyOf<Command::Status>& r) {
  std::printf("state:       %s\n", r.state.c_str());
  std::printf("hydraulics:  %s (supply %.2f MPa)\n", r.hydraulics.c_str(), r.supply_pressure_mpa);
  std::printf("servo:       %s\n", r.servo_mode.c_str());
  std::printf("job:         %s\n", r.job.value_or("none").c_str());
  if (r.fault) std::printf("fault:       %s\n", r.fault->c_str());
  if (r.run) {
    std::printf("run:         %u at sample %lld\n", r.run->id,
                static_cast<long long>(r.run->index));
  }
  std::printf("rig time:    %.3f s (tick %llu)%s\n", r.time_s,
              static_cast<unsigned long long>(r.tick), r.virtual_time ? ", virtual time" : "");
  std::printf("servo loop:  %llu ticks, %llu missed, wake-up max %.1f us\n",
              static_cast<unsigned long long>(r.loop.ticks),
              static_cast<unsigned long long>(r.loop.missed), r.loop.wakeup_us.max);
  std::printf("%-12s %s\n", "reference:", loaded(r.reference).c_str());
  std::printf("%-12s %s\n", "frf:", loaded(r.frf).c_str());
  std::printf("%-12s %s\n", "drive:", loaded(r.drive).c_str());
  if (!r.previous_exit.empty()) std::printf("last exit:   %s\n", r.previous_exit.c_str());
}

/// The identification's coherence warnings, one a line (they are advice, not errors).
void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::printf("coherence warning: %s\n", w.c_str());
}

/// The campaign folder's identification warnings (summary.json, readable by the operator: a
/// file of the folder, not a line of the protocol).
std::vector<std::string> campaign_warnings(const ReplyOf<Command::Campaign>& r) {
  try {
    const json s = json::parse(
        control::read_text_file((std::filesystem::path(r.out) / "summary.json").string()));
    const json warnings = s.value("identification_warnings", json::array());
    std::vector<std::string> out;
    for (const auto& w : warnings) out.push_back(scalar(w));
    return out;
  } catch (const std::exception&) {
    return {};  // the reply itself said what happened; the summary is an extra
  }
}

/// "3 iterations after D0": the reply's `iterations` counts control runs, D0 included.
std::string iteration_count(const ReplyOf<Command::Campaign>& r) {
  const std::uint64_t after = r.iterations > 0 ? r.iterations - 1 : 0;
  return std::to_string(after) + (after == 1 ? " iteration" : " iterations") + " after D0";
}

/// "valve T1_X1 +0.02 for 0.5 s: completed; extends 3.2 mm (6.4 mm/s), ..., polarity as commanded"
void print_valve(const ReplyOf<Command::Valve>& r) {
  std::printf("valve %s %+g for %g s: %s", r.actuator.c_str(), r.offset, r.seconds,
              r.outcome.c_str());
  if (r.moved) {
    std::printf("; %s %+.2f mm (%+.2f mm/s), load pressure %+.2f MPa, force fight up to %.2f MPa",
                r.moved->c_str(), r.displacement_change_mm.value_or(0.0),
                r.velocity_mm_s.value_or(0.0), r.pressure_change_mpa.value_or(0.0),
                r.max_internal_pressure_mpa.value_or(0.0));
    if (r.drift_mm) {
      std::printf(", drift %+.2f mm %+.2f MPa", *r.drift_mm, r.drift_mpa.value_or(0.0));
    }
  }
  if (r.polarity) {
    const std::string evidence = r.evidence.value_or("none");
    std::printf(", polarity %s (%s)", r.polarity->c_str(),
                evidence == "none"
                    ? "no response: stuck, unpowered or unconnected valve, or too small an offset"
                    : ("from the " + evidence).c_str());
  }
  if (r.ended.value_or("time") != "time") {
    std::printf(" (ended early: %s half way to its trip)", r.ended->c_str());
  }
  std::printf("\n");
}

void print_campaign(const std::string& cmd, const ReplyOf<Command::Campaign>& r) {
  print_warnings(campaign_warnings(r));
  std::printf("%s %s: %s in %s", cmd.c_str(), r.result.c_str(), iteration_count(r).c_str(),
              r.out.c_str());
  if (r.worst_rmse_rel) std::printf(" (worst relative RMSE %.1f %%)", 100 * *r.worst_rmse_rel);
  std::printf("\n");
  // campaign --levels: the table runs each level spent, and where it ended.
  for (const auto& l : r.levels.value_or(std::vector<protocol::CampaignLevel>{})) {
    std::printf("  level %g: %d table runs", l.level, l.table_runs);
    if (l.worst_rmse_rel) std::printf(", worst relative RMSE %.1f %%", 100 * *l.worst_rmse_rel);
    std::printf("\n");
  }
}

void print_identify(const ReplyOf<Command::Identify>& r) {
  std::printf("identify: ok, %llu lines", static_cast<unsigned long long>(r.lines));
  if (r.saved) std::printf(", saved to %s", r.saved->c_str());
  std::printf("\n");
  print_warnings(r.warnings);
}

/// Each actuator's fit, then the medians and the `set` that feeds them forward.
void print_friction(const ReplyOf<Command::Friction>& r) {
  std::printf("friction: ok, %zu actuators\n", r.actuators.size());
  std::printf("  %-12s %-4s %12s %16s %12s\n", "actuator", "dof", "coulomb N", "viscous N s/m",
              "residual N");
  for (const auto& a : r.actuators) {
    std::printf("  %-12s %-4s %12.0f %16.0f %12.0f\n", a.actuator.c_str(), a.dof.c_str(),
                a.coulomb_n, a.viscous_nspm, a.residual_n);
  }
  std::printf("  median: Coulomb %.0f N, viscous %.0f N s/m\n", r.coulomb_n, r.viscous_nspm);
  std::printf("  to feed it forward now: shakectl %s\n", r.set.c_str());
  std::printf("  and in the rig's config: servo.friction_compensation.coulomb_n: %.0f\n",
              r.coulomb_n);
}

/// A campaign that ended badly replies with its fields beside the error.
bool carries_campaign(const protocol::ErrorDetail& e) {
  using protocol::ErrorCode;
  for (const auto code :
       {ErrorCode::CampaignDiverged, ErrorCode::CampaignAborted, ErrorCode::CampaignFault}) {
    if (e.code == protocol::error_code_name(code)) return true;
  }
  return false;
}

}  // namespace

void print_reply(const std::string& cmd, const json& r) {
  using protocol::decode;
  if (cmd == "status") return print_status(decode<ReplyOf<Command::Status>>(r));
  if (cmd == "valve") return print_valve(decode<ReplyOf<Command::Valve>>(r));
  if (cmd == "campaign" || cmd == "iterate") {
    return print_campaign(cmd, decode<ReplyOf<Command::Campaign>>(r));
  }
  if (cmd == "identify") return print_identify(decode<ReplyOf<Command::Identify>>(r));
  if (cmd == "friction") return print_friction(decode<ReplyOf<Command::Friction>>(r));
  std::printf("%s: ok", cmd.c_str());
  for (auto it = r.begin(); it != r.end(); ++it) {
    if (it.key() == "id" || it.key() == "ok") continue;
    std::printf("  %s=%s", it.key().c_str(), human(it.value()).c_str());
  }
  std::printf("\n");
}

void print_error_reply(const json& r, const protocol::ErrorDetail& e) {
  std::fprintf(stderr, "shakectl: %s: %s\n", e.code.c_str(), e.message.c_str());
  if (carries_campaign(e)) {
    const auto campaign = protocol::decode<ReplyOf<Command::Campaign>>(r);
    print_warnings(campaign_warnings(campaign));
    std::fprintf(stderr, "campaign folder: %s\n", campaign.out.c_str());
  }
}

}  // namespace shake::daemon::shakectl
