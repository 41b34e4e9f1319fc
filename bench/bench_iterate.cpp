// bench_iterate: one adaptive update (learning step + control step with Broyden) for the
// paper's case, 6 channels x 24,000 samples (20 s plus padding at 1 kHz, 12,001 lines).
// Target: <= 2 ms on one core (a plain numpy version of the same update takes about 20 ms).
//
//   BM_AdaptiveUpdateSpectral    the per-line math only (SpectralIteration), 12,001 lines
//                                (the target) and 1,000 lines (cache-resident, per-line cost)
//   BM_AdaptiveUpdateTimeDomain  what the learning thread does per iteration (DriveIterator):
//                                FFT of both responses, the math, inverse FFT of both drives
//                                and the pre-run limit checks
//   BM_TraditionalUpdate         one traditional step, for comparison
// The plant (C = H D per line) runs with the timer paused.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "config/load.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "control/signal/fft.hpp"

namespace {

using namespace shake::control;
using namespace shake::control::iterate;

constexpr Eigen::Index kSamples = 24000;
constexpr Eigen::Index kChannels = 6;
constexpr Eigen::Index kLines = kSamples / 2 + 1;
constexpr double kFs = 1000.0;

bool in_band(Eigen::Index l) {
  const double f = line_frequency_hz(l, kSamples, kFs);
  return f >= 0.1 && f <= 20.0;
}

struct Problem {
  Eigen::Index lines;
  LineMatrices h{kChannels, kChannels, lines};
  LineMatrices j0{kChannels, kChannels, lines};
  Spectra reference = Spectra::Zero(kChannels, lines);

  explicit Problem(Eigen::Index n_lines) : lines(n_lines) {
    std::mt19937_64 rng(42);
    std::normal_distribution<double> g(0.0, 1.0);
    for (Eigen::Index l = 0; l < lines; ++l) {
      // Every line is iterated, as in the worst case of a broadband reference.
      Eigen::MatrixXcd m(kChannels, kChannels);
      for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = 0.2 * cplx(g(rng), g(rng));
      h[l] = Eigen::MatrixXcd::Identity(kChannels, kChannels) + m;
      j0[l] = h[l].eval().inverse() * std::polar(0.7, 1.0);
      for (Eigen::Index c = 0; c < kChannels; ++c) reference(c, l) = cplx(g(rng), g(rng));
    }
  }
  [[nodiscard]] Spectra respond(const Spectra& d) const {
    Spectra c(kChannels, lines);
    for (Eigen::Index l = 0; l < lines; ++l) c.col(l).noalias() = h[l] * d.col(l);
    return c;
  }
};

const Problem& problem(Eigen::Index lines = kLines) {
  static const Problem full(kLines);
  static const Problem small(1000);
  return lines == kLines ? full : small;
}

shake::config::IterationConfig settings(shake::config::IterationMethod method) {
  shake::config::IterationConfig s;
  s.method = method;
  s.tolerance = 0.0;  // no line freezes: every update does the full work
  return s;
}

void BM_AdaptiveUpdateSpectral(benchmark::State& state) {
  const Problem& p = problem(state.range(0));
  SpectralIteration it(p.reference, p.j0, settings(shake::config::IterationMethod::Adaptive));
  it.record_response(p.respond(it.planned_drive()));
  for (auto _ : state) {
    state.PauseTiming();
    const Spectra c_learn = p.respond(it.planned_drive());
    state.ResumeTiming();
    it.record_response(c_learn);  // alpha_k, control drive
    state.PauseTiming();
    const Spectra c_control = p.respond(it.planned_drive());
    state.ResumeTiming();
    it.record_response(c_control);  // Broyden, freeze test, next learning drive
    benchmark::DoNotOptimize(it.planned_drive().data());
  }
  state.SetItemsProcessed(state.iterations() * p.lines);  // lines per second
}
// 12,001 lines: the paper's case, data from memory. 1,000 lines: in cache, the arithmetic alone.
BENCHMARK(BM_AdaptiveUpdateSpectral)
    ->Arg(kLines)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

/// A circular linear rig in the time domain: drive (m) -> FFT -> H -> inverse FFT -> response.
struct TimeDomainRig {
  const Problem& p = problem();
  RealFft fft{kSamples, kChannels};
  Spectra d;
  TimeSignals c;
  const TimeSignals& respond(const TimeSignals& drive) {
    fft.forward(drive, d);
    fft.inverse(p.respond(d), c);
    return c;
  }
};

void BM_AdaptiveUpdateTimeDomain(benchmark::State& state) {
  const Problem& p = problem();
  shake::config::RigConfig rig =
      shake::config::load_rig_config_or_throw(SHAKE_SOURCE_DIR "/config/sim.yaml");
  rig.iteration = settings(shake::config::IterationMethod::Adaptive);
  rig.iteration.scale_to_limits = true;
  TimeDomainRig plant;
  // A reference of a size the rig can play: scale the spectral one to about 0.2 g RMS.
  TimeSignals r;
  Spectra band = p.reference;
  for (Eigen::Index l = 0; l < kLines; ++l) {
    if (!in_band(l) || l < 10) band.col(l).setZero();
  }
  plant.fft.inverse(band, r);
  r *= 0.2 / std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));
  LineMatrices j0 = p.j0;
  for (Eigen::Index l = 0; l < kLines; ++l) j0[l] *= 1e-3;  // g -> small displacements
  DriveIterator it(rig, r, j0);
  it.record_response(plant.respond(it.next_run().drive));
  for (auto _ : state) {
    const RunPlan& learn = it.next_run();  // inverse FFT + limit check of the learning drive
    state.PauseTiming();
    const TimeSignals c_learn = plant.respond(learn.drive);
    state.ResumeTiming();
    it.record_response(c_learn);
    const RunPlan& control = it.next_run();
    state.PauseTiming();
    const TimeSignals c_control = plant.respond(control.drive);
    state.ResumeTiming();
    it.record_response(c_control);
  }
}
BENCHMARK(BM_AdaptiveUpdateTimeDomain)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_TraditionalUpdate(benchmark::State& state) {
  const Problem& p = problem();
  SpectralIteration it(p.reference, p.j0, settings(shake::config::IterationMethod::Traditional));
  for (auto _ : state) {
    state.PauseTiming();
    const Spectra c = p.respond(it.planned_drive());
    state.ResumeTiming();
    it.record_response(c);
    benchmark::DoNotOptimize(it.planned_drive().data());
  }
}
BENCHMARK(BM_TraditionalUpdate)->Unit(benchmark::kMillisecond)->MinTime(1.0);

/// One secant update (a control run): the pairs into the band sums, a 6 x 6 fit and inverse per
/// band, the next drive. Its lines at 1 Hz / band on the 24 s grid: 24 lines a band.
void BM_SecantUpdate(benchmark::State& state) {
  const Problem& p = problem();
  shake::config::IterationConfig s = settings(shake::config::IterationMethod::Secant);
  SpectralIteration it(p.reference, p.j0, s, {}, 1000.0 / static_cast<double>(kSamples));
  it.record_response(p.respond(it.planned_drive()));
  for (auto _ : state) {
    state.PauseTiming();
    const Spectra c = p.respond(it.planned_drive());
    state.ResumeTiming();
    it.record_response(c);
    benchmark::DoNotOptimize(it.planned_drive().data());
  }
}
BENCHMARK(BM_SecantUpdate)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
