// The servo loop's stability check (control/tuning/loop_stability.hpp), which `set` uses to
// refuse gains: the shipped gains are stable with margin, the gains that shook the table at
// 3.9 g are not, and the margin found is the factor at which the loop does go unstable.
#include <gtest/gtest.h>

#include "control/tuning/loop_stability.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::tuning::tuning_loop_stability_test {
namespace {

servo::ServoGains scaled(const config::RigConfig& rig, double factor) {
  servo::ServoGains g = servo::ServoGains::from_config(rig.servo);
  for (auto& d : g.dof) {
    d.kp *= factor;
    d.kv *= factor;
    d.ka *= factor;
  }
  g.force_balance_gain *= factor;
  return g;
}

TEST(LoopStability, TheShippedGainsAreStableWithMargin) {
  for (const char* name : {"sim.yaml", "sim-bare.yaml"}) {
    const auto rig = test::shipped_rig(name);
    const LoopStability s = analyse_loop(rig, servo::ServoGains::from_config(rig.servo));
    ASSERT_EQ(s.tables.size(), rig.tables.size());
    EXPECT_TRUE(s.stable()) << name << ": " << s.describe();
    EXPECT_GT(s.gain_margin(), 1.5) << name << ": " << s.describe();
    std::printf("%s: %s\n", name, s.describe().c_str());
  }
}

TEST(LoopStability, TheAccelerationGainThatShookTheTableIsUnstable) {
  const auto rig = test::shipped_rig();
  servo::ServoGains g = servo::ServoGains::from_config(rig.servo);
  g.dof[0].ka = 1e6;  // `set servo.gains.x.ka 1e6`: 3.9 g RMS in X on the next play
  const LoopStability s = analyse_loop(rig, g);
  EXPECT_FALSE(s.stable()) << s.describe();
}

TEST(LoopStability, WithoutFeedbackTheTablesDriftSoTheLoopIsNotStable) {
  // Position integrates the valve's flow: with no feedback an eigenvalue sits at 1.
  const auto rig = test::shipped_rig();
  const LoopStability s = analyse_loop(rig, scaled(rig, 0.0));
  EXPECT_FALSE(s.stable()) << s.describe();
  for (const auto& t : s.tables) EXPECT_NEAR(t.spectral_radius, 1.0, 1e-6);
}

TEST(LoopStability, TheMarginIsWhereTheScaledGainsGoUnstable) {
  const auto rig = test::shipped_rig();
  const double m = analyse_loop(rig, servo::ServoGains::from_config(rig.servo)).gain_margin();
  ASSERT_LT(m, 100.0) << "a margin that was found";
  EXPECT_TRUE(analyse_loop(rig, scaled(rig, 0.98 * m)).stable());
  EXPECT_FALSE(analyse_loop(rig, scaled(rig, 1.02 * m)).stable());
  // Scaled by the margin's half, what is left is about two.
  EXPECT_NEAR(analyse_loop(rig, scaled(rig, 0.5 * m)).gain_margin(), 2.0, 0.02);
}

}  // namespace
}  // namespace shake::control::tuning::tuning_loop_stability_test
