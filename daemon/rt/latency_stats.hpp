// Timing statistics of the servo loop: wake-up latency (now - scheduled, cyclictest's measure)
// and compute time (end of tick - wake-up) per tick, plus missed deadlines.
//
// Written by the RT thread once per tick, read by the status path on another thread. The
// scalars (count, sum, min, max, misses) sit behind a seqlock, so a snapshot never mixes two
// ticks; the histograms are relaxed atomics, and percentiles are computed from the snapshot's own
// copy of them. Storage is fixed (1 us buckets up to 10 ms + overflow, ~160 kB): create the
// object before the RT thread starts, never on the RT stack.
#pragma once

#include <atomic>
#include <cstdint>

#include "daemon/rt/latency_histogram.hpp"

namespace shake::daemon::rt {

/// min / average / p99 / max of one timed quantity, in nanoseconds (p99 in whole microseconds).
struct DurationSummary {
  std::uint64_t count = 0;
  std::int64_t min_ns = 0;
  double avg_ns = 0.0;
  std::int64_t p99_ns = 0;
  std::int64_t max_ns = 0;
};

struct LatencySnapshot {
  DurationSummary wakeup;                    ///< now - scheduled, at wake-up
  DurationSummary compute;                   ///< end of tick - wake-up
  std::uint64_t ticks = 0;                   ///< ticks executed
  std::uint64_t missed = 0;                  ///< periods skipped because a tick ended late
  std::uint64_t consecutive_missed = 0;      ///< current run of missed periods
  std::uint64_t max_consecutive_missed = 0;  ///< longest run seen
};

class LatencyStats {
 public:
  static constexpr std::size_t kBuckets = 10'000;  // 1 us each: 0 .. 10 ms
  static constexpr std::int64_t kBucketNs = 1'000;
  using Histogram = LatencyHistogram<kBuckets, kBucketNs>;

  /// One executed tick; `missed` = periods skipped after it (0 when it finished in time).
  /// Returns the current run of consecutive missed periods. Single writer; \note real-time safe.
  std::uint64_t record_tick(std::int64_t wakeup_ns, std::int64_t compute_ns,
                            std::uint64_t missed) noexcept;

  /// A consistent view (any thread, not real-time: copies both histograms).
  [[nodiscard]] LatencySnapshot snapshot() const;

  /// Copies of the raw histograms (any thread, not real-time), e.g. to print them.
  void copy_wakeup_histogram(Histogram::Counts& out) const noexcept { wakeup_hist_.copy_to(out); }
  void copy_compute_histogram(Histogram::Counts& out) const noexcept { compute_hist_.copy_to(out); }

  [[nodiscard]] std::uint64_t ticks() const noexcept {
    return scalars_.ticks.load(std::memory_order_relaxed);
  }

 private:
  struct Moments {
    std::atomic<std::int64_t> sum{0};
    std::atomic<std::int64_t> min{0};
    std::atomic<std::int64_t> max{0};
  };
  struct Scalars {
    std::atomic<std::uint64_t> ticks{0};
    std::atomic<std::uint64_t> missed{0};
    std::atomic<std::uint64_t> consecutive{0};
    std::atomic<std::uint64_t> max_consecutive{0};
    Moments wakeup;
    Moments compute;
  };

  std::atomic<std::uint64_t> seq_{0};  // odd while the writer updates the scalars
  Scalars scalars_;
  Histogram wakeup_hist_;
  Histogram compute_hist_;
};

}  // namespace shake::daemon::rt
