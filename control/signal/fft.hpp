// Multi-channel real FFTs through FFTW3, planned once and reused.
//
// forward:  X[c, k] = sum_{t=0}^{n-1} x[t, c] exp(-2 pi i k t / n),   k = 0 .. n/2
// inverse:  x[t, c] = (1/n) sum_{k=0}^{n-1} X[c, k] exp(+2 pi i k t / n)  (Hermitian extension)
// so inverse(forward(x)) == x. Layouts are those of spectra.hpp: x is samples x channels,
// X is channels x lines (lines = n/2 + 1).
//
// Planning (the constructor) allocates and takes a global planner mutex: do it off the
// real-time path. forward/inverse on correctly sized arguments neither allocate nor lock
// (FFTW's new-array execute functions are thread-safe), so one RealFft per thread may run them
// in a real-time loop.
#pragma once

#include <Eigen/Core>

#include "control/signal/spectra.hpp"

namespace shake::control {

class RealFft {
 public:
  RealFft(Eigen::Index n_samples, Eigen::Index channels);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;
  RealFft(RealFft&& other) noexcept;
  RealFft& operator=(RealFft&& other) noexcept;

  [[nodiscard]] Eigen::Index samples() const { return n_; }
  [[nodiscard]] Eigen::Index channels() const { return channels_; }
  [[nodiscard]] Eigen::Index lines() const { return n_ / 2 + 1; }

  /// X = channels x lines, unnormalised DFT. X is resized only if its shape is wrong.
  void forward(const TimeSignals& x, Spectra& X);
  /// x = samples x channels, scaled by 1/n. x is resized only if its shape is wrong.
  void inverse(const Spectra& X, TimeSignals& x);

 private:
  void release();

  Eigen::Index n_ = 0;
  Eigen::Index channels_ = 0;
  void* forward_plan_ = nullptr;  // fftw_plan, kept opaque so that users need no fftw3.h
  void* inverse_plan_ = nullptr;
  Spectra scratch_;  // c2r destroys its input: X is copied here first
};

}  // namespace shake::control
