// Fixed-bucket histogram of durations, written by one (RT) thread, copied by any other.
//
// Bucket b holds samples with floor(ns / bucket_ns) == b (cyclictest truncates to whole
// microseconds the same way); the last bucket collects everything beyond the range. Buckets are
// relaxed atomics: the single writer needs no read-modify-write, a reader never tears a count.
//
// Percentiles use the nearest-rank definition: the q-quantile of n samples is the sample of rank
// r = ceil(q n) (1-based) in sorted order; here it is reported as the lower edge of the bucket
// that holds rank r, i.e. exactly floor(sorted[r-1] / bucket_ns) * bucket_ns.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace shake::daemon::rt {

template <std::size_t Buckets, std::int64_t BucketNs>
class LatencyHistogram {
  static_assert(Buckets >= 1 && BucketNs >= 1);

 public:
  static constexpr std::size_t kSlots = Buckets + 1;  ///< in-range buckets + overflow
  static constexpr std::int64_t kBucketNs = BucketNs;
  using Counts = std::array<std::uint64_t, kSlots>;

  /// Single writer. \note real-time safe.
  void record(std::int64_t ns) noexcept {
    const std::int64_t b = (ns > 0 ? ns : 0) / BucketNs;
    const std::size_t slot =
        b < static_cast<std::int64_t>(Buckets) ? static_cast<std::size_t>(b) : Buckets;
    counts_[slot].store(counts_[slot].load(std::memory_order_relaxed) + 1,
                        std::memory_order_relaxed);
  }

  /// Copies every bucket (any thread). Not real-time: the copy is ~kSlots loads.
  void copy_to(Counts& out) const noexcept {
    for (std::size_t i = 0; i < kSlots; ++i) out[i] = counts_[i].load(std::memory_order_relaxed);
  }

 private:
  std::array<std::atomic<std::uint64_t>, kSlots> counts_{};
};

/// Nearest-rank q-quantile (0 < q <= 1) of a copied histogram: the lower edge of the bucket
/// holding rank ceil(q n); `overflow_value` when that rank lies in the overflow slot; 0 if empty.
inline std::int64_t histogram_quantile(std::span<const std::uint64_t> counts,
                                       std::int64_t bucket_ns, double q,
                                       std::int64_t overflow_value) noexcept {
  std::uint64_t n = 0;
  for (const std::uint64_t c : counts) n += c;
  if (n == 0) return 0;
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
  if (rank < 1) rank = 1;
  if (rank > n) rank = n;
  std::uint64_t cumulative = 0;
  for (std::size_t b = 0; b < counts.size(); ++b) {
    cumulative += counts[b];
    if (cumulative >= rank) {
      return b + 1 == counts.size() ? overflow_value : static_cast<std::int64_t>(b) * bucket_ns;
    }
  }
  return overflow_value;
}

}  // namespace shake::daemon::rt
