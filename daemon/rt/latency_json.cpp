#include "daemon/rt/latency_json.hpp"

namespace shake::daemon::rt {

namespace {

constexpr double kNsPerUs = 1000.0;

nlohmann::json summary_us(const DurationSummary& d) {
  return {{"min", static_cast<double>(d.min_ns) / kNsPerUs},
          {"avg", d.avg_ns / kNsPerUs},
          {"p99", static_cast<double>(d.p99_ns) / kNsPerUs},
          {"max", static_cast<double>(d.max_ns) / kNsPerUs}};
}

}  // namespace

nlohmann::json to_json(const LatencySnapshot& snapshot, bool fault) {
  return {{"ticks", snapshot.ticks},
          {"missed", snapshot.missed},
          {"consecutive_missed", snapshot.consecutive_missed},
          {"max_consecutive_missed", snapshot.max_consecutive_missed},
          {"wakeup_us", summary_us(snapshot.wakeup)},
          {"compute_us", summary_us(snapshot.compute)},
          {"fault", fault}};
}

}  // namespace shake::daemon::rt
