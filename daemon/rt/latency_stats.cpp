#include "daemon/rt/latency_stats.hpp"

#include <memory>

namespace shake::daemon::rt {

namespace {

// Seqlock without fences (which TSan cannot model): the writer marks the sequence odd, then
// publishes every field with a release store; the reader loads every field with acquire. A
// reader that sees any new field therefore also sees the odd (or a later) sequence on its
// second read and retries.
constexpr auto kRelaxed = std::memory_order_relaxed;
constexpr auto kAcquire = std::memory_order_acquire;

template <class A, class V>
void put(A& a, V v) noexcept {
  a.store(v, std::memory_order_release);
}
template <class A>
auto get(const A& a) noexcept {
  return a.load(kAcquire);
}

}  // namespace

std::uint64_t LatencyStats::record_tick(std::int64_t wakeup_ns, std::int64_t compute_ns,
                                        std::uint64_t missed) noexcept {
  wakeup_hist_.record(wakeup_ns);
  compute_hist_.record(compute_ns);

  const std::uint64_t s = seq_.load(kRelaxed);
  seq_.store(s + 1, kRelaxed);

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
    const std::uint64_t s1 = seq_.load(kAcquire);
    if ((s1 & 1U) != 0) continue;  // writer mid-update: a few ns, retry
    out.ticks = get(sc.ticks);
    out.missed = get(sc.missed);
    out.consecutive_missed = get(sc.consecutive);
    out.max_consecutive_missed = get(sc.max_consecutive);
    sum_wake = get(sc.wakeup.sum);
    out.wakeup.min_ns = get(sc.wakeup.min);
    out.wakeup.max_ns = get(sc.wakeup.max);
    sum_compute = get(sc.compute.sum);
    out.compute.min_ns = get(sc.compute.min);
    out.compute.max_ns = get(sc.compute.max);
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
