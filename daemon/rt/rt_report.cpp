#include "daemon/rt/rt_report.hpp"

#include <spdlog/spdlog.h>

namespace shake::daemon::rt {

void RtReport::merge(const RtReport& other) {
  granted.insert(granted.end(), other.granted.begin(), other.granted.end());
  warnings.insert(warnings.end(), other.warnings.begin(), other.warnings.end());
  if (refusal.empty()) refusal = other.refusal;
}

void RtReport::fail(bool required, const std::string& what) {
  if (!required) {
    warnings.push_back(what + "; running without it");
  } else if (refusal.empty()) {
    refusal = what + "; refusing to start because realtime.require is true";
  }
}

void log_report(const RtReport& report) {
  for (const auto& g : report.granted) spdlog::info("real time: {}", g);
  for (const auto& w : report.warnings) spdlog::warn("real time: {}", w);
  if (!report.refusal.empty()) spdlog::error("real time: {}", report.refusal);
}

}  // namespace shake::daemon::rt
