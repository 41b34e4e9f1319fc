// RMSE, relative RMSE and peak error; the per-run evaluation on exact cases.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/metrics/run_metrics.hpp"
#include "control/metrics/tracking_error.hpp"

namespace shake::control::metrics::metrics_tracking_error_test {
namespace {

Eigen::VectorXd sine_periods(Eigen::Index n, int periods, double amplitude) {
  Eigen::VectorXd x(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    x[i] = amplitude * std::sin(2.0 * std::numbers::pi * periods * static_cast<double>(i) /
                                static_cast<double>(n));
  }
  return x;
}

TEST(MetricsTrackingError, OffsetAndScaleErrors) {
  const Eigen::VectorXd r = sine_periods(4000, 8, 0.4);  // RMS 0.4 / sqrt(2)
  const TrackingError offset = tracking_error(r, r.array() + 0.01);
  EXPECT_NEAR(offset.rmse_abs, 0.01, 1e-12);
  EXPECT_NEAR(offset.rmse_rel, 0.01 / (0.4 / std::sqrt(2.0)), 1e-9);
  const TrackingError scaled = tracking_error(r, 0.9 * r);
  EXPECT_NEAR(scaled.rmse_rel, 0.1, 1e-12);
  EXPECT_NEAR(scaled.peak_target, 0.4, 1e-12);
  EXPECT_NEAR(scaled.peak_error_rel, -0.1, 1e-12);
  const TrackingError zero = tracking_error(Eigen::VectorXd::Zero(10), Eigen::VectorXd::Ones(10));
  EXPECT_DOUBLE_EQ(zero.rmse_abs, 1.0);
  EXPECT_DOUBLE_EQ(zero.rmse_rel, 0.0);
  EXPECT_THROW(tracking_error(r, r.head(10)), std::invalid_argument);
}

TEST(MetricsTrackingError, RunMetricsPerChannel) {
  Eigen::MatrixXd target(6000, 2);
  target.col(0) = sine_periods(6000, 5, 0.3);
  target.col(1) = sine_periods(6000, 17, 0.2) + sine_periods(6000, 3, 0.1);
  Eigen::MatrixXd achieved = target;
  achieved.col(1) *= 1.5;  // linear: the response spectrum scales by 1.5 at every period
  const RunMetrics m = evaluate_run(target, achieved, 1000.0);
  ASSERT_EQ(m.channels.size(), 2u);
  EXPECT_EQ(m.periods_s.size(), 100);
  EXPECT_DOUBLE_EQ(m.channels[0].error.rmse_abs, 0.0);
  EXPECT_DOUBLE_EQ(m.channels[0].spectrum_share_outside, 0.0);
  EXPECT_NEAR(m.channels[1].error.rmse_rel, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(m.channels[1].spectrum_share_outside, 1.0);
  EXPECT_LT((m.psa_achieved.col(1) - 1.5 * m.psa_target.col(1)).norm(),
            1e-12 * m.psa_target.col(1).norm());
  EXPECT_THROW(evaluate_run(target, achieved.leftCols(1), 1000.0), std::invalid_argument);
}

TEST(MetricsTrackingError, InTheControlBandOnlyInBandDifferencesCount) {
  // Achieved = target + 1 % in-band scale error + a 60 Hz ripple above the band, both starting
  // and ending at rest as a run does: in the band only the 1 % counts; broadband the ripple
  // adds to it.
  const Eigen::Index n = 20000;  // 20 s at 1 kHz
  Eigen::MatrixXd target(n, 1), ripple(n, 1);
  const Eigen::VectorXd two_hz = sine_periods(n, 40, 0.3), sixty_hz = sine_periods(n, 1200, 0.03);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = std::sin(std::numbers::pi * static_cast<double>(i) / static_cast<double>(n));
    target(i, 0) = s * s * two_hz[i];
    ripple(i, 0) = s * s * sixty_hz[i];
  }
  const Eigen::MatrixXd achieved = 1.01 * target + ripple;
  MetricsSettings settings;
  settings.band_hz = std::array<double, 2>{0.1, 20.0};
  const RunMetrics m = evaluate_run(target, achieved, 1000.0, settings);
  EXPECT_NEAR(m.channels[0].error.rmse_rel, 0.01, 1e-4);
  const double raw = (achieved - target).norm() / target.norm();
  EXPECT_GT(raw, 0.05);
  EXPECT_NEAR(m.channels[0].error_broadband.rmse_rel, raw, 1e-12);
  // Without a band both are the raw comparison.
  const RunMetrics plain = evaluate_run(target, achieved, 1000.0);
  EXPECT_DOUBLE_EQ(plain.channels[0].error.rmse_rel, plain.channels[0].error_broadband.rmse_rel);
}

TEST(MetricsTrackingError, TheBandEndsAtItsEdgeNotAQuarterAbove) {
  // A 22 Hz ripple (the loaded rig's own vertical motion lies at 20-25 Hz, where the drive is
  // never corrected) does not count in the 0.1-20 Hz error; one at 19.5 Hz counts in full.
  const Eigen::Index n = 20000;  // 20 s at 1 kHz
  const Eigen::VectorXd two_hz = sine_periods(n, 40, 0.3);
  const auto error_with = [&](double ripple_hz) {
    const Eigen::VectorXd ripple = sine_periods(n, static_cast<int>(ripple_hz * 20.0), 0.03);
    Eigen::MatrixXd target(n, 1), achieved(n, 1);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double s = std::sin(std::numbers::pi * static_cast<double>(i) / static_cast<double>(n));
      target(i, 0) = s * s * two_hz[i];
      achieved(i, 0) = target(i, 0) + s * s * ripple[i];
    }
    MetricsSettings settings;
    settings.band_hz = std::array<double, 2>{0.1, 20.0};
    return evaluate_run(target, achieved, 1000.0, settings).channels[0];
  };
  const ChannelMetrics above = error_with(22.0), inside = error_with(19.5);
  EXPECT_LT(above.error.rmse_rel, 1e-3);
  EXPECT_NEAR(above.error_broadband.rmse_rel, 0.1, 2e-3);
  EXPECT_NEAR(inside.error.rmse_rel, inside.error_broadband.rmse_rel, 1e-3);
  EXPECT_NEAR(inside.error.rmse_rel, 0.1, 2e-3);
}

}  // namespace
}  // namespace shake::control::metrics::metrics_tracking_error_test
