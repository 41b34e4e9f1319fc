// What process and thread hardening achieved: granted steps, warnings (went on without), or a
// refusal (realtime.require is set and a privilege is missing). Built before the RT thread runs,
// so it may allocate; a non-RT caller logs it.
#pragma once

#include <string>
#include <vector>

namespace shake::daemon::rt {

struct RtReport {
  std::vector<std::string> granted;   ///< e.g. "mlockall(MCL_CURRENT|MCL_FUTURE)"
  std::vector<std::string> warnings;  ///< a step failed; running without it
  std::string refusal;                ///< non-empty: do not start (names the missing privilege)

  [[nodiscard]] bool ok() const { return refusal.empty(); }
  /// Appends another report's lines; the first refusal wins.
  void merge(const RtReport& other);
  /// A failed step: a refusal when `required`, else a warning.
  void fail(bool required, const std::string& what);
};

/// Logs granted steps at info, warnings at warn, a refusal at error (spdlog; never from RT).
void log_report(const RtReport& report);

}  // namespace shake::daemon::rt
