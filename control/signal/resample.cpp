#include "control/signal/resample.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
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
  std::vector<double> w;
  for (Eigen::Index j = 0; j < n_out; ++j) {
    const double center = static_cast<double>(j) * fs_in_hz / fs_out_hz;  // in input samples
    const auto i0 = static_cast<Eigen::Index>(std::ceil(center - half_samples));
    const auto i1 = static_cast<Eigen::Index>(std::floor(center + half_samples));
    w.resize(static_cast<std::size_t>(i1 - i0 + 1));
    double sum = 0.0;
    for (Eigen::Index i = i0; i <= i1; ++i) {
      const double h = lookup(table, (center - static_cast<double>(i)) * u_per_sample);
      w[static_cast<std::size_t>(i - i0)] = h;
      sum += h;
    }
    const Eigen::Index lo = std::max<Eigen::Index>(i0, 0), hi = std::min(i1, n_in - 1);
    if (lo > hi || sum == 0.0) continue;
    const Eigen::Map<const Eigen::VectorXd> wv(w.data() + (lo - i0), hi - lo + 1);
    y.row(j) = (wv.transpose() * x.middleRows(lo, hi - lo + 1)) / sum;
  }
  return y;
}

}  // namespace shake::control
