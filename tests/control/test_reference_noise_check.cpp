// The reference against the rig's noise floor (daemon/jobs/noise_check.hpp), on closed-form
// cases: white noise of a known PSD against sines of known RMS.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/reference/noise_check.hpp"

namespace shake::control::noise_check_test {
namespace {

/// A flat one-sided PSD `s` (g^2/Hz) on every channel, lines every 0.25 Hz up to 500 Hz.
NoiseFloor flat_floor(const std::vector<std::string>& channels, double s) {
  NoiseFloor f;
  f.channels = channels;
  f.fs_hz = 1000.0;
  f.f_hz = Eigen::VectorXd::LinSpaced(2001, 0.0, 500.0);
  f.psd = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(channels.size()), 2001, s);
  return f;
}

TEST(NoiseCheck, TheFloorIsThePsdOverTheBandAgainstTheReferencesRms) {
  Reference ref;
  ref.channels = {"X1", "Z1", "Y1"};
  ref.fs_hz = 1000.0;
  ref.g = Eigen::MatrixXd::Zero(20000, 3);
  for (Eigen::Index i = 0; i < 20000; ++i) {
    const double t = static_cast<double>(i) / 1000.0;
    ref.g(i, 0) = 0.1 * std::sin(2 * std::numbers::pi * 2.0 * t);    // RMS 0.0707 g
    ref.g(i, 1) = 0.004 * std::sin(2 * std::numbers::pi * 3.0 * t);  // RMS 0.00283 g
  }
  // 1e-8 g^2/Hz over 0.25-20 Hz (80 lines of 0.25 Hz): 2e-7 g^2, 0.000447 g RMS.
  const auto channels = noise_against_reference(flat_floor(ref.channels, 1e-8), ref, {0.2, 20.0});
  ASSERT_EQ(channels.size(), 3u);
  EXPECT_NEAR(channels[0].noise_rms_g, std::sqrt(80 * 0.25 * 1e-8), 1e-9);
  EXPECT_NEAR(channels[0].reference_rms_g, 0.1 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(channels[1].floor_rel(), std::sqrt(2e-7) / (0.004 / std::sqrt(2.0)), 1e-4);
  EXPECT_TRUE(std::isinf(channels[2].floor_rel()));

  const auto warnings = noise_warnings(channels, kNoiseWarnShare);
  ASSERT_EQ(warnings.size(), 1u) << "Z1 only: X1 is far above its noise, Y1 is quiet";
  EXPECT_EQ(warnings[0].rfind("Z1: the reference is 0.0028 g RMS against 0.00045 g", 0), 0u)
      << warnings[0];
  EXPECT_NE(warnings[0].find("noise alone leaves 15.8 % relative RMSE"), std::string::npos)
      << warnings[0];
}

TEST(NoiseCheck, ChannelsThatDifferAreRefused) {
  Reference ref;
  ref.channels = {"X1"};
  ref.g = Eigen::MatrixXd::Zero(10, 1);
  EXPECT_THROW(noise_against_reference(flat_floor({"Y1"}, 1e-8), ref, {0.1, 20.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace shake::control::noise_check_test
