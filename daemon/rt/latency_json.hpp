// The loop's timing status as JSON for the operator's `status` reply, in microseconds (the
// unit cyclictest reports), e.g.
//   {"ticks": 10000, "missed": 3, "consecutive_missed": 0, "max_consecutive_missed": 2,
//    "wakeup_us": {"min": 12.0, "avg": 48.3, "p99": 91.0, "max": 403.2},
//    "compute_us": {...}, "fault": false}
// Not real-time: call from the status thread with a snapshot.
#pragma once

#include <nlohmann/json.hpp>

#include "daemon/rt/latency_stats.hpp"

namespace shake::daemon::rt {

nlohmann::json to_json(const LatencySnapshot& snapshot, bool fault);

}  // namespace shake::daemon::rt
