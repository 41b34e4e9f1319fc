// Conditioning of a 60 s, 6-channel reference to 1 kHz (target <= 50 ms): detrend, resample,
// taper, pad, band-pass, baseline correction, scale to peak.
//
// Each case runs twice: with glibc's default allocator, whose large blocks are fresh mmap()s that
// fault in page by page on every call (expensive on a VM), and with the allocator as shaketabled
// sets it up at start (daemon/rt/hardening.cpp: M_MMAP_MAX 0, no trimming), where the heap is
// reused. The second is what the daemon's learning thread sees.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <random>

#include "control/reference/conditioning.hpp"
#include "control/reference/motion_check.hpp"

namespace {

using namespace shake::control;

RecordSet records(double dt) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 0.1);
  RecordSet set;
  for (const char* name : {"X1", "Y1", "Z1", "X2", "Y2", "Z2"}) {
    Record r;
    r.channel = name;
    r.dt_s = dt;
    r.g.resize(static_cast<Eigen::Index>(60.0 / dt));
    for (Eigen::Index t = 0; t < r.g.size(); ++t) r.g[t] = normal(rng);
    set.push_back(r);
  }
  return set;
}

enum class Heap { GlibcDefault, AsDaemon };

void condition_bench(benchmark::State& state, double dt, Heap heap) {
  if (heap == Heap::AsDaemon) {
    // As shaketabled's tune_malloc(); process-wide, so these cases are registered last.
    mallopt(M_TRIM_THRESHOLD, -1);
    mallopt(M_MMAP_MAX, 0);
  }
  const RecordSet set = records(dt);
  ConditioningSpec spec;
  spec.target_peak_g = std::vector<double>(6, 0.4);
  for (auto _ : state) {
    Conditioned c = condition(set, spec);
    benchmark::DoNotOptimize(c.reference.g.data());
  }
}

/// Records already at the loop rate (no resampling); AT2-like records at 200 Hz and 100 Hz,
/// resampled to 1 kHz.
BENCHMARK_CAPTURE(condition_bench, 60s_6ch_from_1kHz, 0.001, Heap::GlibcDefault)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(condition_bench, 60s_6ch_from_200Hz, 0.005, Heap::GlibcDefault)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(condition_bench, 60s_6ch_from_100Hz, 0.01, Heap::GlibcDefault)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(condition_bench, 60s_6ch_from_1kHz_daemon_heap, 0.001, Heap::AsDaemon)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(condition_bench, 60s_6ch_from_200Hz_daemon_heap, 0.005, Heap::AsDaemon)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(condition_bench, 60s_6ch_from_100Hz_daemon_heap, 0.01, Heap::AsDaemon)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
