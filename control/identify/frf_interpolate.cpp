#include "control/identify/frf_interpolate.hpp"

#include <algorithm>
#include <stdexcept>

namespace shake::control {
namespace {

/// Index k and weight t with value(f) = (1 - t) v[k] + t v[k + 1]; clamped at both ends.
std::pair<Eigen::Index, double> bracket(const Eigen::VectorXd& grid, double f) {
  const Eigen::Index n = grid.size();
  if (n == 1 || f <= grid[0]) return {0, 0.0};
  if (f >= grid[n - 1]) return {n - 2, 1.0};
  const double* it = std::upper_bound(grid.data(), grid.data() + n, f);
  const Eigen::Index k = (it - grid.data()) - 1;
  return {k, (f - grid[k]) / (grid[k + 1] - grid[k])};
}

}  // namespace

Eigen::VectorXd run_grid(Eigen::Index n_samples, double fs_hz) {
  Eigen::VectorXd f(n_samples / 2 + 1);
  for (Eigen::Index l = 0; l < f.size(); ++l) f[l] = line_frequency_hz(l, n_samples, fs_hz);
  return f;
}

LineMatrices interpolate_lines(const LineMatrices& values, const Eigen::VectorXd& from_hz,
                               const Eigen::VectorXd& to_hz) {
  if (from_hz.size() != values.lines() || from_hz.size() < 1) {
    throw std::invalid_argument("interpolate_lines: one frequency per line needed");
  }
  LineMatrices out(values.rows(), values.cols(), to_hz.size());
  for (Eigen::Index l = 0; l < to_hz.size(); ++l) {
    const auto [k, t] = bracket(from_hz, to_hz[l]);
    if (from_hz.size() == 1) {
      out[l] = values[0];
    } else {
      out[l] = (1.0 - t) * values[k] + t * values[k + 1];
    }
  }
  return out;
}

LineMatrices interpolate_frf(const Frf& frf, Eigen::Index n_samples, double fs_hz) {
  return interpolate_lines(frf.h, frf.f_hz, run_grid(n_samples, fs_hz));
}

Eigen::MatrixXd interpolate_coherence(const Frf& frf, Eigen::Index n_samples, double fs_hz) {
  const Eigen::VectorXd to = run_grid(n_samples, fs_hz);
  Eigen::MatrixXd out(frf.coherence.rows(), to.size());
  for (Eigen::Index l = 0; l < to.size(); ++l) {
    const auto [k, t] = bracket(frf.f_hz, to[l]);
    out.col(l) =
        frf.f_hz.size() == 1
            ? Eigen::VectorXd(frf.coherence.col(0))
            : Eigen::VectorXd((1.0 - t) * frf.coherence.col(k) + t * frf.coherence.col(k + 1));
  }
  return out;
}

}  // namespace shake::control
