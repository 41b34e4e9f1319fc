// The SDOF recurrence and the response spectrum against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/metrics/response_spectrum.hpp"

namespace shake::control::metrics::metrics_response_spectrum_test {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFs = 1000.0;

Eigen::VectorXd sine(double amplitude, double f_hz, double duration_s) {
  const auto n = static_cast<Eigen::Index>(duration_s * kFs);
  Eigen::VectorXd a(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a[i] = amplitude * std::sin(2.0 * kPi * f_hz * static_cast<double>(i) / kFs);
  }
  return a;
}

TEST(MetricsResponseSpectrum, HarmonicSteadyStateAmplitude) {
  // x'' + 2 z w x' + w^2 x = -A sin(W t):  |x| = A / sqrt((w^2 - W^2)^2 + (2 z w W)^2)
  for (const double period : {0.1, 0.5, 2.0}) {
    const double zeta = 0.05;
    const double f = 1.3;
    const SdofOscillator osc(period, zeta, 1.0 / kFs);
    Eigen::VectorXd x;
    osc.displacement(sine(0.4, f, 120.0), x);  // transient e^(-z w t) < 1e-5 after 100 s
    const double w = 2.0 * kPi / period;
    const double big_w = 2.0 * kPi * f;
    const double expected =
        0.4 / std::sqrt(std::pow(w * w - big_w * big_w, 2) + std::pow(2.0 * zeta * w * big_w, 2));
    const double measured = x.tail(20000).cwiseAbs().maxCoeff();
    EXPECT_NEAR(measured / expected, 1.0, 2e-4) << "T " << period;
  }
}

TEST(MetricsResponseSpectrum, StepResponseOvershootAndStaticDeflection) {
  // Constant a0 from t = 0: x_max = a0 / w^2 (1 + exp(-z pi / sqrt(1 - z^2))), x_inf = -a0 / w^2.
  const double period = 0.4;
  const double zeta = 0.05;
  const double a0 = 0.3;
  const SdofOscillator osc(period, zeta, 1.0 / kFs);
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(60000, a0);
  const double w = 2.0 * kPi / period;
  const double overshoot = 1.0 + std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(osc.peak_displacement(a) * w * w / a0, overshoot, 1e-5);
  Eigen::VectorXd x;
  osc.displacement(a, x);
  EXPECT_NEAR(x[x.size() - 1] * w * w / a0, -1.0, 1e-9);
}

TEST(MetricsResponseSpectrum, UndampedFreeVibrationKeepsItsAmplitude) {
  // A short pulse, then nothing: with zeta = 0 every later peak is the same (no numerical decay).
  const double period = 0.5;
  const SdofOscillator osc(period, 0.0, 1.0 / kFs);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(30000);
  a.segment(0, 50).setConstant(1.0);
  Eigen::VectorXd x;
  osc.displacement(a, x);
  const double early = x.segment(1000, 1000).cwiseAbs().maxCoeff();
  const double late = x.tail(1000).cwiseAbs().maxCoeff();
  EXPECT_NEAR(late / early, 1.0, 1e-6);
}

TEST(MetricsResponseSpectrum, ShortPeriodTendsToThePeakGroundAcceleration) {
  // Far below resonance the oscillator follows the ground: PSA -> PGA / (1 - (f/f_n)^2).
  const Eigen::VectorXd periods = log_periods(0.05, 5.0, 40);
  const Eigen::VectorXd psa = pseudo_acceleration_spectrum(sine(0.3, 0.5, 20.0), kFs, periods);
  EXPECT_NEAR(psa[0], 0.3 / (1.0 - std::pow(0.5 * 0.05, 2)), 3e-3);
}

TEST(MetricsResponseSpectrum, TheSpectrumStepsEachPeriodAsItsOwnOscillatorDoes) {
  // All periods in one pass against one oscillator per period, on a noisy record with a pulse.
  Eigen::VectorXd a = 0.2 * Eigen::VectorXd::Random(8000);
  a.segment(3000, 40).array() += 1.0;
  const Eigen::VectorXd periods = log_periods(0.05, 5.0, 37);
  const Eigen::VectorXd psa = pseudo_acceleration_spectrum(a, kFs, periods, 0.05);
  ASSERT_EQ(psa.size(), periods.size());
  for (Eigen::Index p = 0; p < periods.size(); ++p) {
    const SdofOscillator osc(periods[p], 0.05, 1.0 / kFs);
    const double one = osc.omega() * osc.omega() * osc.peak_displacement(a);
    EXPECT_NEAR(psa[p], one, 1e-12 * one) << "period " << periods[p] << " s";
  }
  EXPECT_EQ(pseudo_acceleration_spectrum(Eigen::VectorXd::Zero(1), kFs, periods).norm(), 0.0);
}

TEST(MetricsResponseSpectrum, LogPeriodsAndShareOutside) {
  const Eigen::VectorXd t = log_periods(0.05, 5.0, 100);
  EXPECT_DOUBLE_EQ(t[0], 0.05);
  EXPECT_NEAR(t[99], 5.0, 1e-12);
  EXPECT_NEAR(t[50] / t[49], t[1] / t[0], 1e-12);
  Eigen::VectorXd target = Eigen::VectorXd::Ones(10);
  Eigen::VectorXd achieved = target;
  achieved[2] = 1.2;
  achieved[5] = 0.85;
  achieved[7] = 1.05;  // inside +-10 %
  achieved[9] = 0.0;
  EXPECT_DOUBLE_EQ(share_outside(target, achieved, 0.10), 0.3);
  EXPECT_THROW(share_outside(target, Eigen::VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(SdofOscillator(0.5, 1.0, 0.001), std::invalid_argument);
}

}  // namespace
}  // namespace shake::control::metrics::metrics_response_spectrum_test
