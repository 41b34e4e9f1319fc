#include "control/signal/resample.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

namespace shake::control {
namespace {

constexpr int kTablePerCrossing = 1024;

/// Modified Bessel function I0 by its power series (converges fast for beta <= 20).
double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 60; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

/// h(u) for u = 2 fc tau in zero crossings, u in [0, Z], tabulated.
std::vector<double> kernel_table(const ResampleOptions& o) {
  const int size = o.zero_crossings * kTablePerCrossing + 2;
  std::vector<double> table(static_cast<std::size_t>(size), 0.0);
  const double norm = bessel_i0(o.beta);
  for (int i = 0; i < size; ++i) {
    const double u = static_cast<double>(i) / kTablePerCrossing;
    const double r = u / o.zero_crossings;
    if (r >= 1.0) break;
    const double sinc = u == 0.0 ? 1.0 : std::sin(std::numbers::pi * u) / (std::numbers::pi * u);
    table[static_cast<std::size_t>(i)] = sinc * bessel_i0(o.beta * std::sqrt(1.0 - r * r)) / norm;
  }
  return table;
}

double lookup(const std::vector<double>& table, double u) {
  const double a = std::abs(u) * kTablePerCrossing;
  const auto i = static_cast<std::size_t>(a);
  if (i + 1 >= table.size()) return 0.0;
  const double frac = a - static_cast<double>(i);
  return table[i] + frac * (table[i + 1] - table[i]);
}

/// Smallest P with P * fs_in / fs_out a whole number, if there is one of a few thousand.
std::optional<Eigen::Index> repeat_period(double in_per_out) {
  constexpr Eigen::Index kMaxPeriod = 4096;
  for (Eigen::Index p = 1; p <= kMaxPeriod; ++p) {
    const double step = static_cast<double>(p) * in_per_out;
    if (std::abs(step - std::round(step)) < 1e-9 * std::max(1.0, step)) return p;
  }
  return std::nullopt;
}

}  // namespace

Eigen::Index resampled_length(Eigen::Index n, double fs_in_hz, double fs_out_hz) {
  if (n <= 0) return 0;
  // A small tolerance so that e.g. 4000 samples at 100 Hz give exactly 39991 at 1 kHz.
  const double span = static_cast<double>(n - 1) * fs_out_hz / fs_in_hz;
  return static_cast<Eigen::Index>(std::floor(span + 1e-9)) + 1;
}

TimeSignals resample(const TimeSignals& x, double fs_in_hz, double fs_out_hz,
                     const ResampleOptions& o) {
  if (!(fs_in_hz > 0.0) || !(fs_out_hz > 0.0) || o.zero_crossings < 2 || !(o.cutoff > 0.0) ||
      o.cutoff > 1.0) {
    throw std::invalid_argument("resample: need positive rates and a valid kernel");
  }
  const Eigen::Index n_in = x.rows();
  const Eigen::Index n_out = resampled_length(n_in, fs_in_hz, fs_out_hz);
  TimeSignals y = TimeSignals::Zero(n_out, x.cols());
  if (n_in == 0) return y;
  const std::vector<double> table = kernel_table(o);
  const double fc = o.cutoff * 0.5 * std::min(fs_in_hz, fs_out_hz);
  const double u_per_sample = 2.0 * fc / fs_in_hz;  // kernel argument step per input sample
  const double half_samples = o.zero_crossings / u_per_sample;
  // Weights of the output at `center` (in input samples): first tap, taps, their sum.
  struct Taps {
    Eigen::Index first = 0;
    std::vector<double> w;
    double sum = 0.0;
  };
  const auto taps_at = [&](double center, Taps& taps) {
    const auto i0 = static_cast<Eigen::Index>(std::ceil(center - half_samples));
    const auto i1 = static_cast<Eigen::Index>(std::floor(center + half_samples));
    taps.first = i0;
    taps.w.resize(static_cast<std::size_t>(i1 - i0 + 1));
    taps.sum = 0.0;
    for (Eigen::Index i = i0; i <= i1; ++i) {
      const double h = lookup(table, (center - static_cast<double>(i)) * u_per_sample);
      taps.w[static_cast<std::size_t>(i - i0)] = h;
      taps.sum += h;
    }
  };
  const auto apply = [&](Eigen::Index j, const Taps& taps, Eigen::Index shift) {
    const Eigen::Index i0 = taps.first + shift;
    const Eigen::Index i1 = i0 + static_cast<Eigen::Index>(taps.w.size()) - 1;
    const Eigen::Index lo = std::max<Eigen::Index>(i0, 0), hi = std::min(i1, n_in - 1);
    if (lo > hi || taps.sum == 0.0) return;
    const Eigen::Map<const Eigen::VectorXd> wv(taps.w.data() + (lo - i0), hi - lo + 1);
    y.row(j) = (wv.transpose() * x.middleRows(lo, hi - lo + 1)) / taps.sum;
  };
  const double in_per_out = fs_in_hz / fs_out_hz;
  // When fs_out / fs_in is a ratio of small integers (AT2 rates to the loop rate), the output
  // times repeat their offset from the input grid every `period` outputs: the weights of one
  // period are computed once and reused, shifted by a whole number of input samples.
  if (const auto period = repeat_period(in_per_out)) {
    std::vector<Taps> phase(static_cast<std::size_t>(*period));
    for (Eigen::Index p = 0; p < *period; ++p)
      taps_at(static_cast<double>(p) * in_per_out, phase[static_cast<std::size_t>(p)]);
    const auto step = static_cast<Eigen::Index>(
        std::llround(static_cast<double>(*period) * in_per_out));  // input samples per period
    for (Eigen::Index j = 0; j < n_out; ++j)
      apply(j, phase[static_cast<std::size_t>(j % *period)], (j / *period) * step);
  } else {
    Taps taps;
    for (Eigen::Index j = 0; j < n_out; ++j) {
      taps_at(static_cast<double>(j) * in_per_out, taps);
      apply(j, taps, 0);
    }
  }
  return y;
}

}  // namespace shake::control
