// Conditioning of a 60 s, 6-channel reference to 1 kHz (target <= 50 ms): detrend, resample,
// taper, pad, band-pass, baseline correction, scale to peak.
#include <benchmark/benchmark.h>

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

void condition_bench(benchmark::State& state, double dt) {
  const RecordSet set = records(dt);
  ConditioningSpec spec;
  spec.target_peak_g = std::vector<double>(6, 0.4);
  for (auto _ : state) {
    Conditioned c = condition(set, spec);
    benchmark::DoNotOptimize(c.reference.g.data());
  }
}

/// Records already at the loop rate (no resampling).
void BM_Condition_60s_6ch_from_1kHz(benchmark::State& state) {
  condition_bench(state, 0.001);
}
/// AT2-like records at 200 Hz (dt 0.005), resampled to 1 kHz.
void BM_Condition_60s_6ch_from_200Hz(benchmark::State& state) {
  condition_bench(state, 0.005);
}
/// AT2-like records at 100 Hz (dt 0.01), resampled to 1 kHz.
void BM_Condition_60s_6ch_from_100Hz(benchmark::State& state) {
  condition_bench(state, 0.01);
}

BENCHMARK(BM_Condition_60s_6ch_from_1kHz)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Condition_60s_6ch_from_200Hz)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Condition_60s_6ch_from_100Hz)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
