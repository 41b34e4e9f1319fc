#include "daemon/rt/latency_stats.hpp"

#include <memory>

namespace shake::daemon::rt {

namespace {

constexpr auto kRelaxed = std::memory_order_relaxed;

template <class A, class V>
void put(A& a, V v) noexcept {
  a.store(v, kRelaxed);
}

}  // namespace

std::uint64_t LatencyStats::record_tick(std::int64_t wakeup_ns, std::int64_t compute_ns,
                                        std::uint64_t missed) noexcept {
  wakeup_hist_.record(wakeup_ns);
  compute_hist_.record(compute_ns);

  const std::uint64_t s = seq_.load(kRelaxed);
  seq_.store(s + 1, kRelaxed);
  std::atomic_thread_fence(std::memory_order_release);

  Scalars& sc = scalars_;
  const std::uint64_t n = sc.ticks.load(kRelaxed);
  const auto update = [n](Moments& m, std::int64_t v) {
    put(m.sum, m.sum.load(kRelaxed) + v);
    if (n == 0 || v < m.min.load(kRelaxed)) put(m.min, v);
    if (n == 0 || v > m.max.load(kRelaxed)) put(m.max, v);
  };
  update(sc.wakeup, wakeup_ns);
  update(sc.compute, compute_ns);
  put(sc.ticks, n + 1);
  put(sc.missed, sc.missed.load(kRelaxed) + missed);
  const std::uint64_t run = missed == 0 ? 0 : sc.consecutive.load(kRelaxed) + missed;
  put(sc.consecutive, run);
  if (run > sc.max_consecutive.load(kRelaxed)) put(sc.max_consecutive, run);

  seq_.store(s + 2, std::memory_order_release);
  return run;
}

LatencySnapshot LatencyStats::snapshot() const {
  LatencySnapshot out;
  std::int64_t sum_wake = 0;
  std::int64_t sum_compute = 0;
  const Scalars& sc = scalars_;
  for (;;) {
    const std::uint64_t s1 = seq_.load(std::memory_order_acquire);
    if ((s1 & 1U) != 0) continue;  // writer mid-update: a few ns, retry
    out.ticks = sc.ticks.load(kRelaxed);
    out.missed = sc.missed.load(kRelaxed);
    out.consecutive_missed = sc.consecutive.load(kRelaxed);
    out.max_consecutive_missed = sc.max_consecutive.load(kRelaxed);
    sum_wake = sc.wakeup.sum.load(kRelaxed);
    out.wakeup.min_ns = sc.wakeup.min.load(kRelaxed);
    out.wakeup.max_ns = sc.wakeup.max.load(kRelaxed);
    sum_compute = sc.compute.sum.load(kRelaxed);
    out.compute.min_ns = sc.compute.min.load(kRelaxed);
    out.compute.max_ns = sc.compute.max.load(kRelaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (seq_.load(kRelaxed) == s1) break;
  }
  out.wakeup.count = out.ticks;
  out.compute.count = out.ticks;
  if (out.ticks > 0) {
    out.wakeup.avg_ns = static_cast<double>(sum_wake) / static_cast<double>(out.ticks);
    out.compute.avg_ns = static_cast<double>(sum_compute) / static_cast<double>(out.ticks);
  }
  // Off the RT path: the copies live on the heap, not on the caller's stack.
  const auto counts = std::make_unique<Histogram::Counts>();
  wakeup_hist_.copy_to(*counts);
  out.wakeup.p99_ns = histogram_quantile(*counts, kBucketNs, 0.99, out.wakeup.max_ns);
  compute_hist_.copy_to(*counts);
  out.compute.p99_ns = histogram_quantile(*counts, kBucketNs, 0.99, out.compute.max_ns);
  return out;
}

}  // namespace shake::daemon::rt
