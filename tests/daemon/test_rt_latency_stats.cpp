// Latency statistics: exact min/avg/max, p99 against a sorted reference, concurrent snapshots.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "daemon/rt/latency_json.hpp"
#include "daemon/rt/latency_stats.hpp"

namespace rt_latency_stats_test {
namespace {

using shake::daemon::rt::histogram_quantile;
using shake::daemon::rt::LatencyStats;

// Nearest-rank quantile of the raw samples, truncated to the 1 us bucket like the histogram.
std::int64_t reference_quantile_us_edge(std::vector<std::int64_t> samples, double q) {
  std::sort(samples.begin(), samples.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
  return samples[std::max<std::size_t>(rank, 1) - 1] / 1000 * 1000;
}

std::vector<std::int64_t> lognormal_latencies(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::lognormal_distribution<double> dist(std::log(40'000.0), 0.6);  // ~40 us median, long tail
  std::vector<std::int64_t> v(n);
  for (auto& x : v) x = static_cast<std::int64_t>(dist(rng));
  return v;
}

TEST(LatencyStats, MomentsAreExactAndP99MatchesSortedReference) {
  for (const std::uint64_t seed : {1U, 2U, 3U}) {
    const auto wake = lognormal_latencies(20'000, seed);
    const auto compute = lognormal_latencies(20'000, seed + 100);
    auto stats = std::make_unique<LatencyStats>();
    for (std::size_t i = 0; i < wake.size(); ++i) stats->record_tick(wake[i], compute[i], 0);
    const auto s = stats->snapshot();

    EXPECT_EQ(s.ticks, wake.size());
    EXPECT_EQ(s.wakeup.min_ns, *std::min_element(wake.begin(), wake.end()));
    EXPECT_EQ(s.wakeup.max_ns, *std::max_element(wake.begin(), wake.end()));
    double sum = 0;
    for (auto x : wake) sum += static_cast<double>(x);
    EXPECT_NEAR(s.wakeup.avg_ns, sum / static_cast<double>(wake.size()), 1e-6);
    EXPECT_EQ(s.wakeup.p99_ns, reference_quantile_us_edge(wake, 0.99)) << "seed " << seed;
    EXPECT_EQ(s.compute.p99_ns, reference_quantile_us_edge(compute, 0.99)) << "seed " << seed;
  }
}

TEST(LatencyStats, QuantilesAtEveryLevelMatchTheReference) {
  const auto samples = lognormal_latencies(5'001, 9);
  LatencyStats::Histogram hist;
  for (auto x : samples) hist.record(x);
  auto counts = std::make_unique<LatencyStats::Histogram::Counts>();
  hist.copy_to(*counts);
  for (const double q : {0.001, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    EXPECT_EQ(histogram_quantile(*counts, 1000, q, -1), reference_quantile_us_edge(samples, q))
        << "q = " << q;
  }
}

TEST(LatencyStats, SamplesBeyondTheRangeLandInOverflowAndP99ReportsTheMax) {
  auto stats = std::make_unique<LatencyStats>();
  for (int i = 0; i < 98; ++i) stats->record_tick(5'000, 1'000, 0);
  stats->record_tick(20'000'000, 1'000, 0);  // 20 ms: beyond the 10 ms histogram
  stats->record_tick(30'000'000, 1'000, 0);
  const auto s = stats->snapshot();
  EXPECT_EQ(s.wakeup.max_ns, 30'000'000);
  EXPECT_EQ(s.wakeup.p99_ns, 30'000'000) << "rank 99 of 100 is in the overflow slot";
  EXPECT_EQ(s.wakeup.min_ns, 5'000);
}

TEST(LatencyStats, MissesCountAndConsecutiveRunsResetOnAnOnTimeTick) {
  auto stats = std::make_unique<LatencyStats>();
  EXPECT_EQ(stats->record_tick(0, 0, 2), 2U);
  EXPECT_EQ(stats->record_tick(0, 0, 1), 3U);
  EXPECT_EQ(stats->record_tick(0, 0, 0), 0U);
  EXPECT_EQ(stats->record_tick(0, 0, 1), 1U);
  const auto s = stats->snapshot();
  EXPECT_EQ(s.missed, 4U);
  EXPECT_EQ(s.consecutive_missed, 1U);
  EXPECT_EQ(s.max_consecutive_missed, 3U);
}

TEST(LatencyStats, SnapshotsTakenDuringWritesAreConsistent) {
  // Every tick records wake = compute = 1000 + (i % 7): any mix of two ticks would show up as
  // an average or extremum outside what the first `ticks` samples allow.
  auto stats = std::make_unique<LatencyStats>();
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::int64_t i = 0; i < 300'000; ++i) stats->record_tick(1000 + i % 7, 1000 + i % 7, 0);
    done.store(true);
  });
  int checked = 0;
  while (!done.load() || checked < 3) {
    const auto s = stats->snapshot();
    if (s.ticks == 0) continue;
    ++checked;
    const auto n = static_cast<std::int64_t>(s.ticks);
    const std::int64_t r = n % 7;  // sum of 1000 + i % 7 over i < n, in closed form
    const std::int64_t sum = 1000 * n + 21 * (n / 7) + r * (r - 1) / 2;
    ASSERT_DOUBLE_EQ(s.wakeup.avg_ns, static_cast<double>(sum) / static_cast<double>(s.ticks));
    ASSERT_EQ(s.wakeup.min_ns, 1000);
    ASSERT_EQ(s.wakeup.max_ns, s.ticks >= 7 ? 1006 : 1000 + static_cast<std::int64_t>(s.ticks) - 1);
    ASSERT_EQ(s.compute.avg_ns, s.wakeup.avg_ns);
  }
  writer.join();
  EXPECT_EQ(stats->snapshot().ticks, 300'000U);
}

TEST(LatencyStats, StatusJsonReportsMicroseconds) {
  auto stats = std::make_unique<LatencyStats>();
  stats->record_tick(12'000, 30'000, 0);
  stats->record_tick(40'000, 50'500, 2);
  const auto j = shake::daemon::rt::to_json(stats->snapshot(), true);
  EXPECT_EQ(j.at("ticks"), 2);
  EXPECT_EQ(j.at("missed"), 2);
  EXPECT_EQ(j.at("consecutive_missed"), 2);
  EXPECT_DOUBLE_EQ(j.at("wakeup_us").at("min").get<double>(), 12.0);
  EXPECT_DOUBLE_EQ(j.at("wakeup_us").at("avg").get<double>(), 26.0);
  EXPECT_DOUBLE_EQ(j.at("wakeup_us").at("p99").get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(j.at("compute_us").at("max").get<double>(), 50.5);
  EXPECT_EQ(j.at("fault"), true);
}

}  // namespace
}  // namespace rt_latency_stats_test
