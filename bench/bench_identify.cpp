// H1 for 6 x 6 from 120 s at 1 kHz, segment 4096, 50 % overlap (target <= 50 ms; scipy's csd
// over all pairs takes about 650 ms on these machines).
#include <benchmark/benchmark.h>

#include <random>

#include "control/identify/h1_estimator.hpp"
#include "control/identify/impedance.hpp"
#include "control/signal/complex_normal.hpp"

namespace {

using namespace shake::control;

TimeSignals noise(Eigen::Index n, Eigen::Index channels, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  TimeSignals x(n, channels);
  for (Eigen::Index c = 0; c < channels; ++c)
    for (Eigen::Index t = 0; t < n; ++t) x(t, c) = normal(rng);
  return x;
}

void BM_H1_6x6_120s(benchmark::State& state) {
  const TimeSignals x = noise(120000, 6, 1);
  // Coupled responses: a fixed mixing plus a one-sample lag, plus noise.
  Eigen::MatrixXd mix = Eigen::MatrixXd::Identity(6, 6) + 0.2 * Eigen::MatrixXd::Ones(6, 6);
  TimeSignals y = x * mix.transpose() + 0.01 * noise(120000, 6, 2);
  y.bottomRows(119999) += 0.5 * x.topRows(119999);
  H1Spec spec;
  spec.inputs = spec.outputs = {"X1", "Y1", "Z1", "X2", "Y2", "Z2"};
  spec.welch = {4096, 0.5};
  for (auto _ : state) {
    Frf frf = estimate_h1(x, y, spec);
    benchmark::DoNotOptimize(frf.h.data().data());
  }
}
BENCHMARK(BM_H1_6x6_120s)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_RegularisedInverse_6x6_2049Lines(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  LineMatrices h(6, 6, 2049);
  for (Eigen::Index i = 0; i < h.data().size(); ++i)
    h.data().data()[i] = complex_normal(normal, rng);
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(2049, 0.0, 500.0);
  for (auto _ : state) {
    LineMatrices j = regularised_inverse(h, 1e-3, {0.0, 500.0}, f);
    benchmark::DoNotOptimize(j.data().data());
  }
}
BENCHMARK(BM_RegularisedInverse_6x6_2049Lines)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
