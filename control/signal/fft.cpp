#include "control/signal/fft.hpp"

#include <fftw3.h>

#include <mutex>
#include <stdexcept>
#include <utility>

namespace shake::control {
namespace {

// FFTW's planner is not thread-safe; execution on distinct arrays is.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

int as_int(Eigen::Index v) {
  return static_cast<int>(v);
}

}  // namespace

RealFft::RealFft(Eigen::Index n_samples, Eigen::Index channels)
    : n_(n_samples), channels_(channels) {
  if (n_samples < 2 || channels < 1) {
    throw std::invalid_argument("RealFft: need at least 2 samples and 1 channel");
  }
  const Eigen::Index lines = n_ / 2 + 1;
  TimeSignals x(n_, channels_);
  scratch_.resize(channels_, lines);
  int n = as_int(n_);
  // Unaligned: execute on the caller's Eigen arrays, whatever their alignment.
  const unsigned flags = FFTW_ESTIMATE | FFTW_UNALIGNED;
  auto* in = x.data();
  auto* out = reinterpret_cast<fftw_complex*>(scratch_.data());
  std::lock_guard lock(planner_mutex());
  // Input: channel c is a contiguous column (stride 1, distance n). Output: line k of channel c
  // at c + k * channels (stride channels, distance 1).
  forward_plan_ = fftw_plan_many_dft_r2c(1, &n, as_int(channels_), in, nullptr, 1, n, out, nullptr,
                                         as_int(channels_), 1, flags);
  inverse_plan_ = fftw_plan_many_dft_c2r(1, &n, as_int(channels_), out, nullptr, as_int(channels_),
                                         1, in, nullptr, 1, n, flags);
  if (!forward_plan_ || !inverse_plan_) throw std::runtime_error("RealFft: FFTW planning failed");
}

RealFft::~RealFft() {
  release();
}

RealFft::RealFft(RealFft&& other) noexcept
    : n_(other.n_),
      channels_(other.channels_),
      forward_plan_(std::exchange(other.forward_plan_, nullptr)),
      inverse_plan_(std::exchange(other.inverse_plan_, nullptr)),
      scratch_(std::move(other.scratch_)) {}

RealFft& RealFft::operator=(RealFft&& other) noexcept {
  if (this != &other) {
    release();
    n_ = other.n_;
    channels_ = other.channels_;
    forward_plan_ = std::exchange(other.forward_plan_, nullptr);
    inverse_plan_ = std::exchange(other.inverse_plan_, nullptr);
    scratch_ = std::move(other.scratch_);
  }
  return *this;
}

void RealFft::release() {
  std::lock_guard lock(planner_mutex());
  if (forward_plan_) fftw_destroy_plan(static_cast<fftw_plan>(forward_plan_));
  if (inverse_plan_) fftw_destroy_plan(static_cast<fftw_plan>(inverse_plan_));
  forward_plan_ = inverse_plan_ = nullptr;
}

void RealFft::forward(const TimeSignals& x, Spectra& X) {
  if (x.rows() != n_ || x.cols() != channels_) {
    throw std::invalid_argument("RealFft::forward: signal shape does not match the plan");
  }
  if (X.rows() != channels_ || X.cols() != lines()) X.resize(channels_, lines());
  // r2c does not modify its input when planned out of place, so the const_cast is safe.
  fftw_execute_dft_r2c(static_cast<fftw_plan>(forward_plan_), const_cast<double*>(x.data()),
                       reinterpret_cast<fftw_complex*>(X.data()));
}

void RealFft::inverse(const Spectra& X, TimeSignals& x) {
  if (X.rows() != channels_ || X.cols() != lines()) {
    throw std::invalid_argument("RealFft::inverse: spectrum shape does not match the plan");
  }
  if (x.rows() != n_ || x.cols() != channels_) x.resize(n_, channels_);
  scratch_ = X;  // same shape: no allocation
  fftw_execute_dft_c2r(static_cast<fftw_plan>(inverse_plan_),
                       reinterpret_cast<fftw_complex*>(scratch_.data()), x.data());
  x *= 1.0 / static_cast<double>(n_);
}

}  // namespace shake::control
