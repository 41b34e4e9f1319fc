// RealFft against the DFT definition, its inverse, and Parseval's theorem.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/signal/fft.hpp"

namespace signal_fft_test {
namespace {

using shake::control::RealFft;
using shake::control::Spectra;
using shake::control::TimeSignals;

TimeSignals random_signals(Eigen::Index n, Eigen::Index channels, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  TimeSignals x(n, channels);
  for (Eigen::Index c = 0; c < channels; ++c)
    for (Eigen::Index t = 0; t < n; ++t) x(t, c) = normal(rng);
  return x;
}

TEST(SignalFft, ForwardMatchesTheDftDefinitionOnEveryChannel) {
  const Eigen::Index n = 30, channels = 3;
  const TimeSignals x = random_signals(n, channels, 1);
  RealFft fft(n, channels);
  Spectra X;
  fft.forward(x, X);
  ASSERT_EQ(X.rows(), channels);
  ASSERT_EQ(X.cols(), n / 2 + 1);
  for (Eigen::Index c = 0; c < channels; ++c) {
    for (Eigen::Index k = 0; k <= n / 2; ++k) {
      std::complex<double> sum = 0;
      for (Eigen::Index t = 0; t < n; ++t) {
        const double phase =
            -2.0 * std::numbers::pi * static_cast<double>(k * t) / static_cast<double>(n);
        sum += x(t, c) * std::polar(1.0, phase);
      }
      EXPECT_NEAR(std::abs(X(c, k) - sum), 0.0, 1e-10) << "channel " << c << " line " << k;
    }
  }
}

TEST(SignalFft, InverseOfForwardIsIdentityForOddAndEvenLengths) {
  for (const Eigen::Index n : {Eigen::Index{4096}, Eigen::Index{1001}}) {
    const TimeSignals x = random_signals(n, 6, 2);
    RealFft fft(n, 6);
    Spectra X;
    TimeSignals back;
    fft.forward(x, X);
    fft.inverse(X, back);
    EXPECT_LT((back - x).cwiseAbs().maxCoeff(), 1e-12) << "n = " << n;
  }
}

TEST(SignalFft, ParsevalHoldsForTheOneSidedSpectrum) {
  const Eigen::Index n = 2048;
  const TimeSignals x = random_signals(n, 2, 3);
  RealFft fft(n, 2);
  Spectra X;
  fft.forward(x, X);
  for (Eigen::Index c = 0; c < 2; ++c) {
    // sum x^2 = (1/n) sum_k |X_k|^2 over all n lines; inner lines appear twice.
    double spectral = std::norm(X(c, 0)) + std::norm(X(c, n / 2));
    for (Eigen::Index k = 1; k < n / 2; ++k) spectral += 2.0 * std::norm(X(c, k));
    EXPECT_NEAR(spectral / static_cast<double>(n), x.col(c).squaredNorm(), 1e-9 * n);
  }
}

TEST(SignalFft, ACosineLandsOnItsLineWithHalfTheAmplitudeTimesN) {
  const Eigen::Index n = 1000;
  TimeSignals x(n, 1);
  for (Eigen::Index t = 0; t < n; ++t)
    x(t, 0) = 0.3 * std::cos(2.0 * std::numbers::pi * 50.0 * static_cast<double>(t) / 1000.0 + 0.4);
  RealFft fft(n, 1);
  Spectra X;
  fft.forward(x, X);
  EXPECT_NEAR(std::abs(X(0, 50)), 0.3 * 500.0, 1e-9);
  EXPECT_NEAR(std::arg(X(0, 50)), 0.4, 1e-12);
  EXPECT_LT(std::abs(X(0, 49)), 1e-9);
}

}  // namespace
}  // namespace signal_fft_test
