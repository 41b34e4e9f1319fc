// The advice of `reference build` for a reference that does not fit (fit_advice.hpp): one
// amplitude scale for all channels that fits as printed, with its margin, and the lowest
// high-pass that fits when the record is conditioned again with it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "config/load.hpp"
#include "control/reference/conditioning.hpp"
#include "control/reference/fit_advice.hpp"
#include "control/reference/motion_check.hpp"
#include "signal_test_util.hpp"
#include "support/shipped_rig.hpp"

namespace reference_fit_advice_test {
namespace {

using namespace shake::control;

using shake::test::sim_rig;

/// 0.05 g at 0.25 Hz (0.2 m of stroke) under a 0.2 g 4 Hz motion that fits on its own, on Y1;
/// and on X1 the 4 Hz motion alone at half the amplitude.
RecordSet two_channels() {
  Record y, x;
  y.channel = "Y1";
  x.channel = "X1";
  y.dt_s = x.dt_s = 0.001;
  y.g = shake::test::sine(40000, 1000.0, 0.25, 0.05) + shake::test::sine(40000, 1000.0, 4.0, 0.2);
  x.g = shake::test::sine(40000, 1000.0, 4.0, 0.1);
  return {x, y};
}

ReferenceBuilder builder(const RecordSet& records) {
  return [records](std::array<double, 2> band) {
    ConditioningSpec spec;
    spec.band_hz = band;
    return condition(records, spec).reference;
  };
}

/// The number printed after `key` in `text` (as an operator would copy it).
double printed(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return NAN;
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

TEST(ReferenceFitAdvice, TheScaleAsPrintedFitsWithItsMarginForEveryChannel) {
  const RecordSet records = two_channels();
  const Reference ref = builder(records)({0.1, 20.0});
  const MotionCheck check = check_motion(ref, sim_rig());
  ASSERT_FALSE(check.fits());
  const FitAdvice advice = advise_fit(check, sim_rig(), builder(records), {0.1, 20.0});
  const double scale = printed(advice.report(), "--amplitude-scale ");
  ASSERT_GT(scale, 0.0) << advice.report();
  EXPECT_EQ(scale, advice.amplitude_scale);
  Reference scaled = ref;
  scaled.g *= scale;
  const MotionCheck after = check_motion(scaled, sim_rig());
  double worst = 0.0;
  for (const auto& c : after.channels) worst = std::max(worst, c.worst_ratio);
  EXPECT_LE(worst, 0.95) << "5 % margin\n" << after.report();
  EXPECT_GT(worst, 0.90) << "not more than two digits of rounding below it\n" << after.report();
  // One scale: the ratio of the channels' peaks is the record's.
  EXPECT_NEAR(after.channels[1].peak_g / after.channels[0].peak_g,
              check.channels[1].peak_g / check.channels[0].peak_g, 1e-12);
}

TEST(ReferenceFitAdvice, TheHighPassIsTheLowestThatFitsWhenTheRecordIsBuiltAgain) {
  const RecordSet records = two_channels();
  const MotionCheck check = check_motion(builder(records)({0.1, 20.0}), sim_rig());
  const FitAdvice advice = advise_fit(check, sim_rig(), builder(records), {0.1, 20.0});
  const double corner = printed(advice.report(), "--band ");
  ASSERT_GT(corner, 0.1) << advice.report();
  ASSERT_LT(corner, 4.0) << advice.report();
  EXPECT_EQ(corner, advice.high_pass_hz);
  EXPECT_TRUE(check_motion(builder(records)({corner, 20.0}), sim_rig()).fits())
      << "followed exactly, it fits";
  EXPECT_FALSE(check_motion(builder(records)({corner - 0.01, 20.0}), sim_rig()).fits())
      << "0.01 Hz lower does not: it is the lowest at the printed resolution";
}

TEST(ReferenceFitAdvice, NoHighPassWhenTheAccelerationIsWhatDoesNotFit) {
  Record r;
  r.channel = "X1";
  r.dt_s = 0.001;
  r.g = shake::test::sine(20000, 1000.0, 10.0, 3.0);  // 3 g: twice the 1.5 g limit
  const MotionCheck check = check_motion(builder({r})({0.1, 20.0}), sim_rig());
  ASSERT_FALSE(check.fits());
  const FitAdvice advice = advise_fit(check, sim_rig(), builder({r}), {0.1, 20.0});
  EXPECT_EQ(advice.high_pass_hz, 0.0);
  EXPECT_EQ(advice.report().find("--band"), std::string::npos) << advice.report();
  EXPECT_LE(advice.amplitude_scale * 3.0, 0.95 * 1.5 + 1e-9);
}

}  // namespace
}  // namespace reference_fit_advice_test
