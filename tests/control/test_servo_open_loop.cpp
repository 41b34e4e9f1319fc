// The servo's open-loop mode (commissioning's `valve`): one valve at its offset, faded in and
// out, the others at null; a stop fades it out from where it is; an abort ramps it; the end
// holds at the pose measured then. Frozen sensor values, no plant.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "config/load.hpp"
#include "control/servo/servo_controller.hpp"

namespace shake::control::servo::servo_open_loop_test {
namespace {

struct OpenLoopServo {
  std::vector<double> l = std::vector<double>(16, 0.0);
  std::vector<double> p = std::vector<double>(16, 0.0);
  std::vector<double> a = std::vector<double>(16, 0.0);
  std::vector<double> valve = std::vector<double>(16, 0.0);
  ServoController servo{
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml")};
  OpenLoopServo() {
    tick();
    servo.arm();
  }
  void tick() { servo.tick({l, p, a}, RigCommand{}, valve); }
  /// Ticks `n` times; the valve of `actuator` at each.
  std::vector<double> run(int n, int actuator) {
    std::vector<double> out;
    for (int i = 0; i < n; ++i) {
      tick();
      out.push_back(valve[static_cast<std::size_t>(actuator)]);
    }
    return out;
  }
};

TEST(ServoOpenLoop, OneValveHoldsItsOffsetBetweenFadesTheOthersStayAtNull) {
  OpenLoopServo s;
  // The table is off its hold pose: in Hold the loop would command every actuator.
  s.l[4] = s.l[5] = 0.004;
  ASSERT_TRUE(s.servo.open_loop(5, 0.02, 300));
  EXPECT_EQ(s.servo.mode(), ServoMode::OpenLoop);
  std::vector<double> u;
  for (int i = 0; i < 300; ++i) {
    s.tick();
    u.push_back(s.valve[5]);
    for (int k = 0; k < 16; ++k) {
      if (k == 5) continue;
      ASSERT_EQ(s.valve[static_cast<std::size_t>(k)], 0.0) << "valve " << k << " tick " << i;
    }
  }
  // 20 ms raised-cosine fades: rising from the first tick, the plateau, falling to the last.
  EXPECT_GT(u[0], 0.0);
  EXPECT_LT(u[0], 0.001);
  for (int i = 1; i < 20; ++i)
    EXPECT_GT(u[static_cast<std::size_t>(i)], u[static_cast<std::size_t>(i - 1)]);
  for (int i = 19; i <= 280; ++i) EXPECT_DOUBLE_EQ(u[static_cast<std::size_t>(i)], 0.02) << i;
  for (int i = 281; i < 300; ++i)
    EXPECT_LT(u[static_cast<std::size_t>(i)], u[static_cast<std::size_t>(i - 1)]);
  EXPECT_GT(u.back(), 0.0);
  EXPECT_LT(u.back(), 0.001);
  // Then Hold at the pose measured at the end, not the one before: no pull back.
  EXPECT_EQ(s.servo.mode(), ServoMode::Hold);
  s.tick();
  for (double v : s.valve) EXPECT_NEAR(v, 0.0, 1e-12);
}

TEST(ServoOpenLoop, AStopFadesTheOffsetOutFromWhereItIsThenHolds) {
  OpenLoopServo s;
  ASSERT_TRUE(s.servo.open_loop(0, -0.03, 2000));
  const auto rise = s.run(8, 0);  // part-way up the fade-in
  s.servo.fade_out();
  const auto fall = s.run(8, 0);
  EXPECT_EQ(s.servo.mode(), ServoMode::Hold) << "as many ticks down as it took up";
  EXPECT_LT(std::abs(fall.front()), std::abs(rise.back())) << "no jump";
  for (std::size_t i = 1; i + 1 < fall.size(); ++i)
    EXPECT_LT(std::abs(fall[i]), std::abs(fall[i - 1]));

  // From the plateau: one whole fade.
  ASSERT_TRUE(s.servo.open_loop(0, -0.03, 2000));
  s.run(100, 0);
  s.servo.fade_out();
  const auto down = s.run(20, 0);
  EXPECT_NEAR(down.front(), -0.03, 0.001);
  EXPECT_EQ(s.servo.mode(), ServoMode::Hold);
}

TEST(ServoOpenLoop, AnAbortRampsTheOffsetToNullThenOff) {
  OpenLoopServo s;
  ASSERT_TRUE(s.servo.open_loop(9, 0.04, 2000));
  s.run(100, 9);
  s.servo.abort();
  const auto ramp = s.run(50, 9);
  EXPECT_NEAR(ramp.front(), 0.04, 0.002);
  EXPECT_NEAR(ramp.back(), 0.0, 1e-3);
  EXPECT_EQ(s.servo.mode(), ServoMode::Off);
  s.tick();
  for (double v : s.valve) EXPECT_EQ(v, 0.0);
}

TEST(ServoOpenLoop, FromOffItGoesBackToOffWithTheValvesAtNull) {
  OpenLoopServo s;
  s.servo.disarm();  // pressure on, no loop closed yet: where valve polarity is checked
  ASSERT_TRUE(s.servo.open_loop(3, -0.01, 100));
  const auto u = s.run(100, 3);
  EXPECT_DOUBLE_EQ(u[50], -0.01);
  EXPECT_EQ(s.servo.mode(), ServoMode::Off);
  s.tick();
  for (double v : s.valve) EXPECT_EQ(v, 0.0);
}

TEST(ServoOpenLoop, OnlyFromHoldOrOffAndOnlyForAnActuatorOfTheRig) {
  OpenLoopServo s;
  EXPECT_FALSE(s.servo.open_loop(16, 0.01, 100)) << "sim.yaml has 16 actuators";
  EXPECT_FALSE(s.servo.open_loop(-1, 0.01, 100));
  EXPECT_FALSE(s.servo.open_loop(0, std::nan(""), 100));
  s.servo.start_drive();
  EXPECT_FALSE(s.servo.open_loop(0, 0.01, 100)) << "not while a drive plays";
}

}  // namespace
}  // namespace shake::control::servo::servo_open_loop_test
