// The stroke/velocity/acceleration check, and the synthetic earthquake of the demo.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <regex>

#include "config/load.hpp"
#include "control/reference/conditioning.hpp"
#include "control/reference/motion_check.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "control/signal/welch.hpp"
#include "signal_test_util.hpp"
#include "support/shipped_rig.hpp"

namespace reference_motion_test {
namespace {

using namespace shake::control;

using shake::test::sim_rig;

/// A conditioned single-sine reference on channel `name`: a = A sin(w t). The taper is long
/// against the period, so the ramps leave no velocity offset and d = A g / w^2 in between.
Reference sine_reference(const std::string& name, double f_hz, double amplitude_g) {
  Record r;
  r.channel = name;
  r.dt_s = 0.001;
  r.g = shake::test::sine(30000, 1000.0, f_hz, amplitude_g);
  ConditioningSpec spec;
  spec.taper_s = 5.0;
  return condition({r}, spec).reference;
}

TEST(ReferenceMotionCheck, SinePeaksMatchTheClosedForm) {
  const double f = 1.0, amp = 0.3, w = 2.0 * std::numbers::pi * f, g = 9.80665;
  const MotionCheck check = check_motion(sine_reference("X1", f, amp), sim_rig());
  ASSERT_EQ(check.channels.size(), 1u);
  const ChannelFit& c = check.channels[0];
  EXPECT_NEAR(c.peak_g, amp, 0.005 * amp);
  EXPECT_NEAR(c.peak_velocity_mps, amp * g / w, 0.02 * amp * g / w);
  // The ends (tapers, drift removal) leave a few per cent on the stroke.
  EXPECT_NEAR(c.peak_displacement_m, amp * g / (w * w), 0.05 * amp * g / (w * w));
  EXPECT_TRUE(check.fits()) << check.report();  // 7.5 cm of 10 cm
  EXPECT_NE(check.report().find("X1: peak 0.300 g"), std::string::npos) << check.report();
  // A limit with the digits of the peak beside it (before: 0.0746 m against 0.100 m), and how
  // close to it with one decimal.
  EXPECT_TRUE(
      std::regex_search(check.report(), std::regex(R"(m \(limits \d+\.\d{3} g / \d+\.\d{3} m/s / )"
                                                   R"(\d+\.\d{4} m\): fits \(\d+\.\d %)")))
      << check.report();
}

TEST(ReferenceMotionCheck, ARotationIsInRadiansAndBoundByTheAngleLimit) {
  // sim-6dof.yaml's RX1: an angular acceleration in rad/s^2, integrated without g; its limit is
  // limits.rotation_rad (0.02 rad). 0.5 rad/s^2 at 1 Hz turns the table 0.0127 rad.
  const auto rig = shake::test::shipped_rig("sim-6dof.yaml");
  const double f = 1.0, amp = 0.5, w = 2.0 * std::numbers::pi * f;
  const MotionCheck check = check_motion(sine_reference("RX1", f, amp), rig);
  const ChannelFit& c = check.channels[0];
  EXPECT_TRUE(c.rotation);
  EXPECT_NEAR(c.peak_g, amp, 0.005 * amp) << "rad/s^2, as given";
  EXPECT_NEAR(c.peak_velocity_mps, amp / w, 0.02 * amp / w);
  EXPECT_NEAR(c.peak_displacement_m, amp / (w * w), 0.05 * amp / (w * w));
  EXPECT_NEAR(c.worst_ratio, c.peak_displacement_m / rig.limits.rotation_rad, 1e-12);
  EXPECT_TRUE(check.fits()) << check.report();
  EXPECT_TRUE(std::regex_search(
      check.report(),
      std::regex(R"(RX1: peak 0\.[45]\d\d rad/s\^2 / \d\.\d{4} rad/s / \d\.\d{5} rad )"
                 R"(\(limit 0\.02000 rad\): fits)")))
      << check.report();
  // Twice as much at half the frequency: 8 times the angle, past the limit.
  const MotionCheck over = check_motion(sine_reference("RX1", 0.5, 1.0), rig);
  EXPECT_FALSE(over.fits()) << over.report();
}

TEST(ReferenceMotionCheck, TooMuchStrokeSaysByHowMuch) {
  // 0.3 g at 0.5 Hz needs 0.30 m of stroke: three times the 0.10 m limit.
  const Reference ref = sine_reference("Y1", 0.5, 0.3);
  const MotionCheck check = check_motion(ref, sim_rig());
  const ChannelFit& c = check.channels[0];
  ASSERT_FALSE(check.fits());
  EXPECT_NEAR(c.worst_ratio, c.peak_displacement_m / 0.10, 1e-12);
  EXPECT_GT(c.worst_ratio, 2.5);
  const std::string report = check.report();
  EXPECT_NE(report.find("Y1:"), std::string::npos);
  EXPECT_NE(report.find("does NOT fit"), std::string::npos) << report;
}

TEST(ReferenceSynthetic, DemoReferenceHasSixChannelsPeaksQuietEndsAndFitsTheShippedRig) {
  const SyntheticSpec spec;
  const Reference ref = synthetic_earthquake(spec, 42);
  EXPECT_EQ(ref.channels, (std::vector<std::string>{"X1", "Y1", "Z1", "X2", "Y2", "Z2"}));
  EXPECT_EQ(ref.fs_hz, 1000.0);
  EXPECT_GE(ref.duration_s(), 20.0 + 2.0);
  for (Eigen::Index c = 0; c < 6; ++c) {
    const double target = (c % 3 == 2) ? 0.4 * 2.0 / 3.0 : 0.4;
    const double peak = ref.g.col(c).cwiseAbs().maxCoeff();
    EXPECT_LE(peak, target + 1e-12);
    EXPECT_GT(peak, 0.95 * target);
    // >= 1 s quiet at both ends (filter ringing and the slow drift correction only, < 0.5 %
    // of the peak), exactly at rest at the ends.
    EXPECT_LT(ref.g.col(c).head(1000).cwiseAbs().maxCoeff(), 5e-3 * target) << c;
    EXPECT_LT(ref.g.col(c).tail(1000).cwiseAbs().maxCoeff(), 5e-3 * target) << c;
    EXPECT_LT(std::abs(ref.g(0, c)), 1e-9);
  }
  const MotionCheck check = check_motion(ref, sim_rig());
  EXPECT_TRUE(check.fits()) << check.report();
}

TEST(ReferenceSynthetic, TableTwoIsTableOneDelayedByTheWavePassage) {
  const SyntheticSpec spec;
  const Reference ref = synthetic_earthquake(spec, 5);
  const auto delay = static_cast<Eigen::Index>(spec.wave_passage_delay_s * 1000.0);
  const Eigen::Index n = ref.g.rows() - delay;
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double err =
        (ref.g.col(c + 3).segment(delay, n) - ref.g.col(c).head(n)).cwiseAbs().maxCoeff();
    EXPECT_LT(err, 0.01 * ref.g.col(c).cwiseAbs().maxCoeff()) << c;
  }
}

TEST(ReferenceSynthetic, SeededAndBandLimited) {
  const SyntheticSpec spec;
  const Reference a = synthetic_earthquake(spec, 9), b = synthetic_earthquake(spec, 9);
  EXPECT_EQ(a.g, b.g);
  EXPECT_NE(synthetic_earthquake(spec, 10).g, a.g);
  const Eigen::MatrixXd psd = welch_psd(a.g, 1000.0, {4096, 0.5});
  double total = 0.0, above = 0.0;
  for (Eigen::Index k = 0; k < psd.cols(); ++k) {
    total += psd(0, k);
    if (static_cast<double>(k) * 1000.0 / 4096.0 > 26.0) above += psd(0, k);
  }
  EXPECT_LT(above, 1e-8 * total);
  // Horizontal RMS of an earthquake-like record at 0.4 g peak: ~0.05-0.15 g over the motion.
  const double rms = std::sqrt(a.g.col(0).segment(1500, 20000).squaredNorm() / 20000.0);
  EXPECT_GT(rms, 0.05);
  EXPECT_LT(rms, 0.2);
}

}  // namespace
}  // namespace reference_motion_test
