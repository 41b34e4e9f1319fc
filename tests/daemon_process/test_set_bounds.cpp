// `set` on a servo gain: bounded by servo.gain_max and by the loop's stability margin
// (servo.min_gain_margin), refused with the reason and nothing changed; the daemon itself.
#include <gtest/gtest.h>

#include "config/load.hpp"
#include "control/tuning/loop_stability.hpp"
#include "daemon_process.hpp"

namespace shake::test::set_bounds_test {
namespace {

/// The smallest x.ka within servo.gain_max whose loop keeps less than min_gain_margin.
double first_refused_ka(const config::RigConfig& rig) {
  for (double ka = rig.servo.gains[0].ka; ka <= rig.servo.gain_max.ka; ka *= 1.05) {
    auto next = rig;
    next.servo.gains[0].ka = ka;
    const auto loop = control::tuning::analyse_loop(
        next, control::servo::ServoGains::from_config(next.servo), rig.servo.min_gain_margin);
    if (loop.gain_margin() < rig.servo.min_gain_margin) return ka;
  }
  return 0;
}

TEST(DaemonSet, AGainBeyondItsRangeOrItsStabilityMarginIsRefusedAndChangesNothing) {
  DaemonProcess d;
  const auto rig = config::load_rig_config_or_throw(d.rig());
  const double shipped = rig.servo.gains[0].ka;
  const double refused = first_refused_ka(rig);
  ASSERT_GT(refused, shipped) << "a value inside servo.gain_max the margin check refuses";
  std::printf("x.ka: shipped %.4g, gain_max %.4g, first refused for the margin %.4g\n", shipped,
              rig.servo.gain_max.ka, refused);

  UnixClient c(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  // The value that shook X at 3.9 g RMS: outside the range.
  json r = request(c, {{"cmd", "set"}, {"path", "servo.gains.x.ka"}, {"value", 1e6}});
  EXPECT_EQ(error_code(r), "bad_value") << r.dump();
  EXPECT_NE(error_message(r).find("gain_max"), std::string::npos) << r.dump();
  // Inside the range, but the loop would keep too little margin.
  r = request(c, {{"cmd", "set"}, {"path", "servo.gains.x.ka"}, {"value", refused}});
  EXPECT_EQ(error_code(r), "bad_value") << r.dump();
  EXPECT_NE(error_message(r).find("min_gain_margin"), std::string::npos) << r.dump();
  EXPECT_NE(error_message(r).find("gain margin"), std::string::npos) << r.dump();
  // Nothing changed: the next accepted set reports the shipped value as the old one.
  const double fine = 0.5 * (shipped + refused / 1.05);
  r = request(c, {{"cmd", "set"}, {"path", "servo.gains.x.ka"}, {"value", fine}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  EXPECT_DOUBLE_EQ(r["old"].get<double>(), shipped);
  EXPECT_EQ(request(c, {{"cmd", "status"}})["fault"], nullptr);
}

}  // namespace
}  // namespace shake::test::set_bounds_test
