// The daemon core's small parts: `set` paths and ranges, monitor signal names, who may move
// the table.
#include <gtest/gtest.h>

#include "config/load.hpp"
#include "daemon/core/permissions.hpp"
#include "daemon/core/servo_settings.hpp"
#include "daemon/core/signal_select.hpp"

namespace shake::daemon::core_parts_test {
namespace {

config::RigConfig bare_rig() {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim-bare.yaml");
}

TEST(ServoSettings, AppliesAGainAndReportsTheOldValue) {
  auto rig = bare_rig();
  const double before = rig.servo.gains[1].kv;
  const SettingChange c = apply_setting(rig, "servo.gains.y.kv", before + 1.0);
  ASSERT_TRUE(c.error.empty()) << c.error;
  EXPECT_TRUE(c.servo);
  EXPECT_EQ(c.old_value, before);
  EXPECT_EQ(rig.servo.gains[1].kv, before + 1.0);
}

TEST(ServoSettings, LimitsAreNotServoSettings) {
  auto rig = bare_rig();
  const SettingChange c = apply_setting(rig, "limits.displacement_m.z", 0.05);
  ASSERT_TRUE(c.error.empty()) << c.error;
  EXPECT_FALSE(c.servo);
  EXPECT_EQ(rig.limits.displacement_m[2], 0.05);
}

TEST(ServoSettings, ADisplacementLimitBeyondAnActuatorsHalfStrokeIsRefused) {
  // The loader's stroke cross-check holds for `set` too: 0.25 m strokes, so +-0.125 m along
  // the X actuators at most.
  auto rig = bare_rig();
  const double before = rig.limits.displacement_m[0];
  const SettingChange c = apply_setting(rig, "limits.displacement_m.x", 0.2);
  EXPECT_NE(c.error.find("limits.displacement_m.x = 0.2 m would let a drive move T1_X1 0.2 m, "
                         "beyond its half stroke of 0.125 m"),
            std::string::npos)
      << c.error;
  EXPECT_EQ(rig.limits.displacement_m[0], before) << "nothing changed";
  EXPECT_TRUE(apply_setting(rig, "limits.displacement_m.x", 0.12).error.empty());
}

TEST(ServoSettings, RefusesUnknownPathsAndValuesOutOfRangeWithoutChangingAnything) {
  auto rig = bare_rig();
  const auto kp = rig.servo.gains[0].kp;
  const auto limit = rig.servo.valve_limit;
  EXPECT_NE(apply_setting(rig, "servo.gains.x.kq", 1).error.find("unknown setting"),
            std::string::npos);
  EXPECT_NE(apply_setting(rig, "servo.gains.x.kp", -1).error.find("[0, 36]"), std::string::npos);
  EXPECT_NE(apply_setting(rig, "servo.valve_limit", 0.0).error.find("(0, 1]"), std::string::npos);
  EXPECT_FALSE(apply_setting(rig, "servo.valve_limit", std::nan("")).error.empty());
  EXPECT_FALSE(apply_setting(rig, "limits.velocity_mps.w", 1).error.empty());
  EXPECT_FALSE(apply_setting(rig, "servo", 1).error.empty());
  const auto friction = rig.servo.friction_compensation.coulomb_n;
  EXPECT_NE(apply_setting(rig, "servo.friction_compensation.coulomb_n", -5)
                .error.find("servo.friction_compensation.coulomb_n must be in [0, 100000]"),
            std::string::npos);
  EXPECT_NE(apply_setting(rig, "servo.friction_compensation.smoothing_mps", 0.01)
                .error.find("unknown setting"),
            std::string::npos)
      << "only what `friction` measures is settable";
  EXPECT_EQ(rig.servo.gains[0].kp, kp);
  EXPECT_EQ(rig.servo.valve_limit, limit);
  EXPECT_EQ(rig.servo.friction_compensation.coulomb_n, friction);
}

// What `friction` prints to feed forward is a path `set` takes, and it changes a servo setting.
TEST(ServoSettings, TheFrictionFeedForwardIsAServoSetting) {
  auto rig = bare_rig();
  const SettingChange c = apply_setting(rig, "servo.friction_compensation.coulomb_n", 297);
  ASSERT_TRUE(c.error.empty()) << c.error;
  EXPECT_TRUE(c.servo);
  EXPECT_EQ(rig.servo.friction_compensation.coulomb_n, 297.0);
}

TEST(SignalSelect, ResolvesActuatorChannelAndRigSignals) {
  const auto rig = bare_rig();
  const std::string actuator = rig.tables[1].actuators[2].name;
  const auto a = find_signal(rig, actuator + ".valve");
  ASSERT_TRUE(a.ref) << a.error;
  SampleRecord r;
  r.valve[static_cast<std::size_t>(rig.actuator_index(actuator))] = 0.25f;
  r.drive_m[3] = 0.5f;
  r.feedback_m[3] = 0.125f;
  r.supply_pressure_pa = 2e7f;
  EXPECT_EQ(a.ref->value(r), 0.25);
  const auto e = find_signal(rig, rig.channels[3].name + ".error");
  ASSERT_TRUE(e.ref) << e.error;
  EXPECT_EQ(e.ref->value(r), 0.375);
  EXPECT_EQ(find_signal(rig, "supply_pressure").ref->value(r), 20.0) << "MPa, as in status";
}

TEST(SignalSelect, NamesWhatExistsForAnUnknownSignal) {
  const auto rig = bare_rig();
  EXPECT_NE(find_signal(rig, "X1.velocity").error.find(".response"), std::string::npos);
  EXPECT_NE(find_signal(rig, "nothing").error.find("unknown signal"), std::string::npos);
  EXPECT_FALSE(find_signal(rig, rig.tables[0].actuators[0].name + ".temperature").ref);
}

TEST(Permissions, RootConfiguredUsersAndGroupMembersMayMove) {
  config::DaemonConfig d;
  d.motion_users = {"alice"};
  d.motion_groups = {"shaketable"};
  PeerCredentials p;
  p.uid = 0;
  EXPECT_TRUE(may_move(p, d));
  p.uid = 1000;
  p.user = "alice";
  EXPECT_TRUE(may_move(p, d));
  p.user = "bob";
  p.groups = {"bob", "users"};
  EXPECT_FALSE(may_move(p, d));
  p.groups.push_back("shaketable");
  EXPECT_TRUE(may_move(p, d));
}

}  // namespace
}  // namespace shake::daemon::core_parts_test
