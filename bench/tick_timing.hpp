// Per-tick timing for the benchmarks that time one tick at a time, as the RT loop sees it.
#pragma once

#include <time.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace shake::bench {

/// CLOCK_MONOTONIC in nanoseconds.
inline long long now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

/// The q-quantile (0..1) of per-tick times in ns, in microseconds; sorts `t`.
inline double quantile_us(std::vector<long long>& t, double q) {
  std::sort(t.begin(), t.end());
  return static_cast<double>(t[static_cast<std::size_t>(q * static_cast<double>(t.size() - 1))]) /
         1000.0;
}

}  // namespace shake::bench
