// Shared layouts of multi-channel signals, spectra and per-line matrices.
//
// Time signals are samples x channels (one contiguous column per channel, as FFTW wants).
// Spectra are channels x lines (one contiguous column per frequency line, so that all the
// per-line linear algebra of identification and iteration works on contiguous n-vectors).
// A LineMatrices holds one rows x cols complex matrix per line, stored side by side.
#pragma once

#include <Eigen/Core>
#include <complex>

namespace shake::control {

using cplx = std::complex<double>;
using TimeSignals = Eigen::MatrixXd;  ///< samples x channels
using Spectra = Eigen::MatrixXcd;     ///< channels x lines (line l is column l)

/// One rows x cols complex matrix per frequency line: line l is data.middleCols(l*cols, cols).
class LineMatrices {
 public:
  LineMatrices() = default;
  LineMatrices(Eigen::Index rows, Eigen::Index cols, Eigen::Index lines)
      : rows_(rows),
        cols_(cols),
        lines_(lines),
        data_(Eigen::MatrixXcd::Zero(rows, cols * lines)) {}

  [[nodiscard]] Eigen::Index rows() const { return rows_; }
  [[nodiscard]] Eigen::Index cols() const { return cols_; }
  [[nodiscard]] Eigen::Index lines() const { return lines_; }

  auto operator[](Eigen::Index line) { return data_.middleCols(line * cols_, cols_); }
  auto operator[](Eigen::Index line) const { return data_.middleCols(line * cols_, cols_); }

  [[nodiscard]] const Eigen::MatrixXcd& data() const { return data_; }
  Eigen::MatrixXcd& data() { return data_; }

 private:
  Eigen::Index rows_ = 0;
  Eigen::Index cols_ = 0;
  Eigen::Index lines_ = 0;
  Eigen::MatrixXcd data_;
};

/// Frequency of line `l` of an N-point real FFT at sampling rate fs.
inline double line_frequency_hz(Eigen::Index line, Eigen::Index n_samples, double fs_hz) {
  return static_cast<double>(line) * fs_hz / static_cast<double>(n_samples);
}

}  // namespace shake::control
