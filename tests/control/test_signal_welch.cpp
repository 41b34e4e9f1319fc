// Welch spectral matrices: Parseval, a sine's power, Hermitian symmetry, cross-spectrum phase.
#include <gtest/gtest.h>

#include <numbers>

#include "control/signal/welch.hpp"
#include "signal_test_util.hpp"

namespace signal_welch_test {
namespace {

using namespace shake::control;
using shake::test::sine;
using shake::test::white_noise;

TEST(SignalWelch, PsdIntegratesToTheMeanSquare) {
  const double fs = 1000.0;
  const TimeSignals x = white_noise(120000, 3, 11, 0.7);
  const WelchOptions o{4096, 0.5};
  const Eigen::MatrixXd psd = welch_psd(x, fs, o);
  const double df = fs / 4096.0;
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double mean_square = x.col(c).squaredNorm() / static_cast<double>(x.rows());
    EXPECT_NEAR(psd.row(c).sum() * df, mean_square, 0.01 * mean_square) << "channel " << c;
    // White noise: flat density sigma^2 / (fs / 2) away from DC and Nyquist.
    const double flat = 0.49 / 500.0;
    EXPECT_NEAR(psd.row(c).segment(10, 2000).mean(), flat, 0.02 * flat);
  }
}

TEST(SignalWelch, SinePowerIsHalfItsSquaredAmplitude) {
  const double fs = 1000.0, f = 1000.0 * 200.0 / 4096.0;  // on a line of the grid
  TimeSignals x(60000, 1);
  x.col(0) = sine(60000, fs, f, 2.0);
  const Eigen::MatrixXd psd = welch_psd(x, fs, {4096, 0.5});
  // Hann spreads a sine over 3 lines; their sum times df is the power A^2 / 2 (Parseval).
  const double power = psd.row(0).segment(198, 5).sum() * fs / 4096.0;
  EXPECT_NEAR(power, 2.0, 2.0 * 1e-3);
}

TEST(SignalWelch, CrossSpectrumOfADelayedCopyHasLinearPhaseAndUnitCoherence) {
  const double fs = 1000.0;
  const Eigen::Index n = 100000, delay = 5;
  const TimeSignals w = white_noise(n + delay, 1, 5);
  TimeSignals z(n, 2);
  z.col(0) = w.col(0).segment(delay, n);  // x(t)
  z.col(1) = w.col(0).segment(0, n);      // y(t) = x(t - delay)
  const CrossSpectra cs = welch_cross_spectra(z, fs, {1024, 0.5});
  EXPECT_EQ(cs.segments, welch_segments(n, {1024, 0.5}));
  for (Eigen::Index k = 5; k < 100; k += 7) {
    const auto s = cs.s[k];
    EXPECT_LT(std::abs(s(0, 1) - std::conj(s(1, 0))), 1e-12 * std::abs(s(0, 1)));
    const double expected = -2.0 * std::numbers::pi * cs.f_hz[k] * delay / fs;
    EXPECT_NEAR(std::arg(s(1, 0)), std::remainder(expected, 2.0 * std::numbers::pi), 0.02);
    const double coherence = std::norm(s(1, 0)) / (s(0, 0).real() * s(1, 1).real());
    EXPECT_GT(coherence, 0.97);
  }
}

TEST(SignalWelch, RecordShorterThanASegmentIsRefused) {
  const TimeSignals x = white_noise(1000, 1, 1);
  EXPECT_THROW(welch_psd(x, 1000.0, {4096, 0.5}), std::invalid_argument);
  EXPECT_THROW(welch_psd(x, 1000.0, {256, 0.99}), std::invalid_argument);
}

}  // namespace
}  // namespace signal_welch_test
