#include <algorithm>
#include <cstdio>

#include "daemon/rt/preflight.hpp"

namespace shake::daemon::rt {

bool any_refusal(const std::vector<PreflightCheck>& checks) {
  return std::any_of(checks.begin(), checks.end(),
                     [](const PreflightCheck& c) { return c.level == CheckLevel::Refusal; });
}

std::string format_preflight(const std::vector<PreflightCheck>& checks) {
  std::string out;
  int refusals = 0, warnings = 0;
  for (const auto& c : checks) {
    char head[64];
    std::snprintf(head, sizeof head, "  %-14s %-8s ", c.name.c_str(), level_name(c.level));
    out += head + c.finding + "\n";
    if (!c.fix.empty()) out += std::string(26, ' ') + "fix: " + c.fix + "\n";
    refusals += c.level == CheckLevel::Refusal ? 1 : 0;
    warnings += c.level == CheckLevel::Warning ? 1 : 0;
  }
  out += "result: " + std::to_string(refusals) + " refusal(s), " + std::to_string(warnings) +
         " warning(s): " +
         (refusals > 0   ? "this machine cannot run the servo loop on time as configured"
          : warnings > 0 ? "the loop runs, without the guarantees the warnings name"
                         : "ready for the servo loop") +
         "\n";
  return out;
}

}  // namespace shake::daemon::rt
