// Band-pass, resampler and tapers: in-band content kept, out-of-band content removed.
#include <gtest/gtest.h>

#include "control/signal/band_pass.hpp"
#include "control/signal/integrate.hpp"
#include "control/signal/resample.hpp"
#include "control/signal/taper.hpp"
#include "signal_test_util.hpp"

namespace signal_filters_test {
namespace {

using namespace shake::control;
using shake::test::sine;

double max_abs(const Eigen::VectorXd& v) {
  return v.cwiseAbs().maxCoeff();
}

TEST(SignalBandPass, KeepsInBandSinesWithoutPhaseShiftAndRemovesOutOfBandOnes) {
  const double fs = 1000.0;
  const Eigen::Index n = 40000;
  TimeSignals x(n, 2);
  x.col(0) = sine(n, fs, 2.0, 1.0, 0.3);
  x.col(1) = sine(n, fs, 2.0, 1.0, 0.3) + sine(n, fs, 0.02, 1.0) + sine(n, fs, 60.0, 1.0);
  const TimeSignals y = band_pass(x, fs, {0.1, 20.0});
  // Away from the record's ends (where the sines start abruptly) the 2 Hz sine passes intact.
  const Eigen::Index a = 10000, m = 20000;
  const Eigen::VectorXd in_band = sine(n, fs, 2.0, 1.0, 0.3).segment(a, m);
  EXPECT_LT(max_abs(y.col(0).segment(a, m) - in_band), 2e-3);
  EXPECT_LT(max_abs(y.col(1).segment(a, m) - in_band), 0.05);
}

TEST(SignalBandPass, DcAndHighFrequencyNoiseAreGone) {
  const double fs = 1000.0;
  const Eigen::Index n = 20000;
  TimeSignals x = TimeSignals::Constant(n, 1, 3.0);
  x.col(0) += sine(n, fs, 200.0, 1.0);
  const TimeSignals y = band_pass(x, fs, {0.5, 20.0});
  EXPECT_LT(max_abs(y.col(0).segment(5000, 10000)), 0.02);
}

TEST(SignalResample, UpsamplingReproducesInBandSines) {
  const double fs_in = 100.0, fs_out = 1000.0;
  TimeSignals x(4000, 1);
  x.col(0) = sine(4000, fs_in, 7.0, 0.5, 0.2) + sine(4000, fs_in, 31.0, 0.2);
  const TimeSignals y = resample(x, fs_in, fs_out);
  ASSERT_EQ(y.rows(), 39991);
  const Eigen::VectorXd exact = sine(39991, fs_out, 7.0, 0.5, 0.2) + sine(39991, fs_out, 31.0, 0.2);
  // Interior only: samples outside the record count as zero.
  EXPECT_LT(max_abs(y.col(0).segment(1000, 37000) - exact.segment(1000, 37000)), 2e-3);
}

TEST(SignalResample, NonIntegerRatioOfSimilitudeScalingIsExactInBand) {
  const double fs_in = 100.0 * std::sqrt(2.0), fs_out = 1000.0;  // dt / sqrt(2)
  const Eigen::Index n = 3000;
  TimeSignals x(n, 1);
  x.col(0) = sine(n, fs_in, 5.0, 1.0);
  const TimeSignals y = resample(x, fs_in, fs_out);
  const Eigen::VectorXd exact = sine(y.rows(), fs_out, 5.0, 1.0);
  EXPECT_LT(max_abs(y.col(0).segment(2000, y.rows() - 4000) - exact.segment(2000, y.rows() - 4000)),
            2e-3);
}

TEST(SignalResample, WeightsReusedPerPhaseMatchWeightsComputedPerSample) {
  // 100 -> 1000 Hz repeats every 10 outputs (weights cached per phase); a rate 1e-7 off has
  // no short period (weights per sample). Over the first 2000 outputs the two time grids
  // differ by at most 2e-4 input samples, so the outputs must agree closely.
  TimeSignals x(400, 2);
  x.col(0) = sine(400, 100.0, 7.0, 0.5, 0.2);
  x.col(1) = sine(400, 100.0, 23.0, 0.3, 1.0);
  const TimeSignals cached = resample(x, 100.0, 1000.0);
  const TimeSignals direct = resample(x, 100.0, 1000.0 * (1.0 + 1e-7));
  ASSERT_EQ(cached.rows(), direct.rows());
  EXPECT_LT((cached - direct).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SignalResample, DecimationAttenuatesContentAboveTheNewNyquist) {
  const double fs_in = 1000.0, fs_out = 100.0;
  const Eigen::Index n = 20000;
  TimeSignals keep(n, 1), alias(n, 1);
  keep.col(0) = sine(n, fs_in, 10.0, 1.0);
  alias.col(0) = sine(n, fs_in, 70.0, 1.0);  // would fold to 30 Hz
  const TimeSignals yk = resample(keep, fs_in, fs_out);
  const TimeSignals ya = resample(alias, fs_in, fs_out);
  const Eigen::Index m = yk.rows() - 200;
  EXPECT_LT(max_abs(yk.col(0).segment(100, m) - sine(yk.rows(), fs_out, 10.0, 1.0).segment(100, m)),
            2e-3);
  EXPECT_LT(max_abs(ya.col(0).segment(100, m)), 1e-3);  // better than -60 dB
}

TEST(SignalIntegrate, ClosedFormForAPolynomialAndStreamingEqualsCumulative) {
  // a = 1 + t: trapezoid is exact for a linear integrand: v = t + t^2 / 2.
  const double dt = 1e-3;
  const Eigen::Index n = 3001;
  TimeSignals a(n, 2);
  for (Eigen::Index t = 0; t < n; ++t) {
    a(t, 0) = 1.0 + static_cast<double>(t) * dt;
    a(t, 1) = std::sin(0.01 * static_cast<double>(t));
  }
  const TimeSignals v = integrate(a, dt), d = integrate(v, dt);
  const double T = static_cast<double>(n - 1) * dt;
  EXPECT_NEAR(v(n - 1, 0), T + 0.5 * T * T, 1e-12);
  Eigen::Index visited = 0;
  double worst = 0.0;
  for_each_integral(a, dt, [&](Eigen::Index t, const auto& vt, const auto& dt_row) {
    worst = std::max(
        {worst, (vt - v.row(t)).cwiseAbs().maxCoeff(), (dt_row - d.row(t)).cwiseAbs().maxCoeff()});
    ++visited;
  });
  EXPECT_EQ(visited, n);
  EXPECT_LT(worst, 1e-12);
}

TEST(SignalTaper, RampsBothEndsToZeroAndLeavesTheMiddle) {
  TimeSignals x = TimeSignals::Ones(1000, 2);
  cosine_taper(x, 100);
  EXPECT_LT(x(0, 0), 1e-3);
  EXPECT_LT(x(999, 1), 1e-3);
  EXPECT_DOUBLE_EQ(x(500, 0), 1.0);
  EXPECT_NEAR(x(49, 0) + x(50, 0), 1.0, 0.02);  // half-way up the ramp
  const TimeSignals p = pad_quiet(x, 10, 20);
  EXPECT_EQ(p.rows(), 1030);
  EXPECT_EQ(p.topRows(10).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(p(510, 0), 1.0);
}

TEST(SignalTaper, FastFftLengthsHaveOnlySmallPrimeFactors) {
  EXPECT_EQ(fast_fft_length(1000), 1000);
  EXPECT_EQ(fast_fft_length(1001), 1024);
  EXPECT_EQ(fast_fft_length(7), 8);
}

}  // namespace
}  // namespace signal_filters_test
