#include "daemon/core/loop_status_of.hpp"

#include "daemon/rt/latency_stats.hpp"
#include "hal/backend.hpp"

namespace shake::daemon {
namespace {

constexpr double kNsPerUs = 1000.0;

protocol::LatencyUs in_us(const rt::DurationSummary& d) {
  return {.min = static_cast<double>(d.min_ns) / kNsPerUs,
          .avg = d.avg_ns / kNsPerUs,
          .p99 = static_cast<double>(d.p99_ns) / kNsPerUs,
          .max = static_cast<double>(d.max_ns) / kNsPerUs};
}

}  // namespace

protocol::LoopStatus loop_status_of(const rt::LatencySnapshot& latency, bool deadline_fault,
                                    const hal::IoStats& io) {
  return {.ticks = latency.ticks,
          .missed = latency.missed,
          .consecutive_missed = latency.consecutive_missed,
          .max_consecutive_missed = latency.max_consecutive_missed,
          .wakeup_us = in_us(latency.wakeup),
          .compute_us = in_us(latency.compute),
          .fault = deadline_fault,
          .io = {.ioctls_per_tick = io.ioctls_per_tick,
                 .io_us = {.last = io.last_us, .avg = io.avg_us, .max = io.max_us}}};
}

}  // namespace shake::daemon
