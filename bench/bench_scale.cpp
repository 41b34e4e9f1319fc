// What the controller costs as the rig grows (issue 27): per channel count n = 6, 12, 18, 24 and
// record length 20, 60, 150 s at 1 kHz,
//   identification  H1 and coherence of an n-input excitation record (Welch, 4096-point
//                   segments, 50 % overlap: the shipped rigs' identification section);
//   update step     what the learning thread does between two runs: the FFT of the response,
//                   the per-line update of the default method (secant) over the control band
//                   (0.1-20 Hz), the inverse FFT of the next drive; and the heap the iteration
//                   holds (mallinfo2 before and after it is made);
// and per servo rate 1, 2, 4 kHz with 16 and 32 actuators (sim-bare.yaml and sim-array4.yaml)
// the servo law and the safety monitor of one tick (bench_safety_monitor's readings), each tick
// timed on its own: median, p99 and the p99's share of the period. Then the fitted exponents:
// the update's slope in n (log-log, at 60 s) and in N (at 12 channels), and the identification's.
// Medians of `repeats` runs; wants a quiet machine.
//   build/bench/bench_scale [repeats]
#include <malloc.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/moving_rig_readings.hpp"
#include "bench/tick_timing.hpp"
#include "config/load.hpp"
#include "control/identify/h1_estimator.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "control/safety/safety_monitor.hpp"
#include "control/servo/servo_controller.hpp"
#include "control/signal/fft.hpp"

namespace {

using namespace shake::control;
using iterate::SpectralIteration;
using shake::bench::now_ns;

constexpr double kFs = 1000.0;
const std::vector<int> kChannels = {6, 12, 18, 24};
const std::vector<double> kSeconds = {20.0, 60.0, 150.0};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Least-squares slope of log y on log x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += std::log(x[i]);
    my += std::log(y[i]);
  }
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

TimeSignals noise(Eigen::Index samples, Eigen::Index channels, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  TimeSignals x(samples, channels);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = g(rng);
  return x;
}

/// Seconds of one H1 estimate of n inputs and outputs over `samples`.
double identification_s(int n, Eigen::Index samples) {
  const TimeSignals x = noise(samples, n, 1);
  const Eigen::MatrixXd mix = Eigen::MatrixXd::Identity(n, n) + 0.2 * noise(n, n, 2);
  const TimeSignals y = x * mix.transpose() + 0.05 * noise(samples, n, 3);
  H1Spec spec;
  for (int c = 0; c < n; ++c) spec.inputs.push_back("C" + std::to_string(c + 1));
  spec.outputs = spec.inputs;
  spec.fs_hz = kFs;
  const long long t0 = now_ns();
  const Frf frf = estimate_h1(x, y, spec);
  const long long t1 = now_ns();
  if (frf.f_hz.size() == 0) std::abort();
  return static_cast<double>(t1 - t0) * 1e-9;
}

struct UpdateCost {
  double seconds = 0;
  double held_mib = 0;  ///< with the FFT's buffers and the run's drive and response
};

/// The heap in use, mmapped blocks (every large matrix) included.
double heap_mib() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / (1024.0 * 1024.0);
}

/// A campaign of `method` for n channels over `samples`, on a linear plant (a random n x n
/// per line of the band, identity elsewhere): the median of five update steps after D0's run
/// and one more (the secant's first pair, the adaptive method's first learning run), and what
/// the iteration holds meanwhile (its state and the model it was given).
UpdateCost update_cost(int n, Eigen::Index samples, shake::config::IterationMethod method) {
  const Eigen::Index lines = samples / 2 + 1;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Index> band;
  for (Eigen::Index l = 0; l < lines; ++l) {
    const double f = line_frequency_hz(l, samples, kFs);
    if (f >= 0.1 && f <= 20.0) band.push_back(l);
  }
  std::vector<Eigen::MatrixXcd> h;
  const double heap0 = heap_mib();
  UpdateCost cost;
  {
    LineMatrices j0(n, n, lines);  // zero outside the control band, as an FRF's inverse is
    Spectra reference = Spectra::Zero(n, lines);
    for (const Eigen::Index l : band) {
      Eigen::MatrixXcd m = Eigen::MatrixXcd::Identity(n, n);
      for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] += 0.2 * cplx(g(rng), g(rng));
      j0[l] = m.inverse() * std::polar(0.9, 0.2);
      h.push_back(std::move(m));
      for (Eigen::Index c = 0; c < n; ++c) reference(c, l) = cplx(g(rng), g(rng));
    }
    shake::config::IterationConfig settings;
    settings.method = method;
    settings.tolerance = 0.0;
    RealFft fft(samples, n);
    TimeSignals response(samples, n), drive(samples, n);
    Spectra c(n, lines);
    SpectralIteration it(reference, j0, settings, {}, kFs / static_cast<double>(samples));
    const auto respond = [&](const Spectra& d) {
      Spectra out = d;
      for (std::size_t b = 0; b < band.size(); ++b)
        out.col(band[b]).noalias() = h[b] * d.col(band[b]);
      return out;
    };
    it.record_response(respond(it.planned_drive()));  // D0's run
    it.record_response(respond(it.planned_drive()));  // the second run
    std::vector<double> times;
    for (int k = 0; k < 5; ++k) {
      fft.inverse(respond(it.planned_drive()), response);  // the run, untimed
      const long long t0 = now_ns();
      fft.forward(response, c);                // the run's response
      it.record_response(c);                   // the update, every line of the band
      fft.inverse(it.planned_drive(), drive);  // the next drive
      times.push_back(static_cast<double>(now_ns() - t0) * 1e-9);
      if (!std::isfinite(drive(0, 0))) std::abort();
    }
    cost.seconds = median(times);
    cost.held_mib = heap_mib() - heap0;
  }
  return cost;
}

/// The shipped rig of `tables` tables (sim-bare.yaml's two, sim-array4.yaml's four) at
/// `fs_hz`, loaded as the daemon loads it, so that what follows from the rate (the servo's
/// filters, the monitor's times) follows it here too.
shake::config::RigConfig rig_of(int tables, double fs_hz) {
  const std::string file = std::string(SHAKE_SOURCE_DIR) + "/config/" +
                           (tables == 2 ? "sim-bare.yaml" : "sim-array4.yaml");
  std::string text = shake::config::load_rig_config_or_throw(file).source_text;
  const std::string rate = "fs_hz: 1000 ";
  const auto at = text.find(rate);
  if (at == std::string::npos) throw std::runtime_error(file + ": no '" + rate + "'");
  text.replace(at, rate.size(), "fs_hz: " + std::to_string(static_cast<int>(fs_hz)) + " ");
  const shake::config::LoadResult loaded = shake::config::parse_rig_config(text, file);
  if (!loaded.ok() || loaded.rig->actuator_count() != 8 * tables) {
    throw std::runtime_error(file + " at " + std::to_string(fs_hz) + " Hz does not load");
  }
  return *loaded.rig;
}

struct TickCost {
  double median_us = 0, p99_us = 0;
};

/// The servo law and the safety monitor of one tick (bench_safety_monitor's moving readings).
TickCost tick_cost(int tables, double fs_hz, int ticks) {
  const auto rig = rig_of(tables, fs_hz);
  servo::ServoController law(rig);
  safety::SafetyMonitor monitor(rig);
  std::vector<double> valve(static_cast<std::size_t>(rig.actuator_count()));
  shake::bench::MovingRigReadings moving(rig);
  const servo::RigCommand cmd{};
  moving.read(0);
  law.tick(moving.sensors(), cmd, valve);
  law.arm();
  std::vector<long long> t(static_cast<std::size_t>(ticks));
  int trips = 0;
  for (int tick = 1; tick <= ticks; ++tick) {
    moving.read(tick);
    const long long start = now_ns();
    law.tick(moving.sensors(), cmd, valve);
    monitor.update(moving.readings(), law);
    t[static_cast<std::size_t>(tick - 1)] = now_ns() - start;
    trips += monitor.trip() != nullptr ? 1 : 0;
  }
  if (trips > 0) std::fprintf(stderr, "%d ticks tripped: not a normal tick's figures\n", trips);
  return {shake::bench::quantile_us(t, 0.5), shake::bench::quantile_us(t, 0.99)};
}

}  // namespace

int main(int argc, char** argv) {
  using shake::config::IterationMethod;
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  std::printf("## Identification and one update step (medians of %d)\n\n", repeats);
  std::printf(
      "| channels | record | identification | update step, secant | held | update step, "
      "adaptive | held |\n| --- | --- | --- | --- | --- | --- | --- |\n");
  // Per method (0 secant, 1 adaptive, 2 identification): the figures along n at 60 s and
  // along N at 12 channels, for the fitted exponents.
  std::vector<double> along_n[3], along_s[3], n_axis, s_axis;
  for (const int n : kChannels) {
    for (const double seconds : kSeconds) {
      const auto samples = static_cast<Eigen::Index>(seconds * kFs);
      std::vector<double> times[3];
      double held[2] = {0, 0};
      for (int r = 0; r < repeats; ++r) {
        times[2].push_back(identification_s(n, samples));
        int k = 0;
        for (const IterationMethod m : {IterationMethod::Secant, IterationMethod::Adaptive}) {
          const UpdateCost u = update_cost(n, samples, m);
          times[k].push_back(u.seconds);
          held[k++] = u.held_mib;
        }
      }
      double med[3];
      for (int k = 0; k < 3; ++k) med[k] = median(times[k]);
      std::printf("| %d | %.0f s | %.3f s | %.1f ms | %.1f MiB | %.1f ms | %.1f MiB |\n", n,
                  seconds, med[2], 1e3 * med[0], held[0], 1e3 * med[1], held[1]);
      std::fflush(stdout);
      for (int k = 0; k < 3; ++k) {
        if (seconds == 60.0) along_n[k].push_back(med[k]);
        if (n == 12) along_s[k].push_back(med[k]);
      }
      if (seconds == 60.0) n_axis.push_back(n);
      if (n == 12) s_axis.push_back(seconds);
    }
  }
  std::printf(
      "\nFitted exponents (log-log least squares; n at 60 s, N at 12 channels): secant update "
      "n^%.2f N^%.2f; adaptive update n^%.2f N^%.2f; identification n^%.2f N^%.2f.\n\n",
      slope(n_axis, along_n[0]), slope(s_axis, along_s[0]), slope(n_axis, along_n[1]),
      slope(s_axis, along_s[1]), slope(n_axis, along_n[2]), slope(s_axis, along_s[2]));

  std::printf("## The servo law and the safety monitor, one tick\n\n");
  std::printf(
      "| actuators | rate | median | p99 | p99 / period |\n| --- | --- | --- | --- | --- |\n");
  for (const int tables : {2, 4}) {
    for (const double fs : {1000.0, 2000.0, 4000.0}) {
      std::vector<double> med, p99;
      for (int r = 0; r < repeats; ++r) {
        const TickCost c = tick_cost(tables, fs, 100000);
        med.push_back(c.median_us);
        p99.push_back(c.p99_us);
      }
      const double p = median(p99);
      std::printf("| %d | %.0f Hz | %.2f us | %.2f us | %.1f %% |\n", 8 * tables, fs, median(med),
                  p, 100.0 * p * 1e-6 * fs);
      std::fflush(stdout);
    }
  }
  return 0;
}
