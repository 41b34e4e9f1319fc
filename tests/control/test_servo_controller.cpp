// The servo law's modes and algebra, on frozen sensor values (no plant).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "config/load.hpp"
#include "control/servo/servo_controller.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::servo::servo_controller_test {
namespace {

using shake::test::sim_rig;

struct Sensors {
  std::vector<double> l = std::vector<double>(16, 0.0);
  std::vector<double> p = std::vector<double>(16, 0.0);
  std::vector<double> a = std::vector<double>(16, 0.0);
  SensorView view() const { return {l, p, a}; }
};

/// A controller on sim.yaml with the given fade ramp, one tick at rest, then armed.
struct ArmedServo {
  Sensors s;
  std::vector<double> valve = std::vector<double>(16, 0.0);
  ServoController servo;
  explicit ArmedServo(double ramp_s) : servo(with_ramp(ramp_s)) {
    servo.tick(s.view(), RigCommand{}, valve);
    servo.arm();
  }
  static config::RigConfig with_ramp(double ramp_s) {
    auto rig = sim_rig();
    rig.servo.arm_ramp_s = ramp_s;
    return rig;
  }
};

TEST(ServoController, OffKeepsValvesAtNull) {
  ServoController servo(sim_rig());
  Sensors s;
  s.l[0] = 0.01;
  std::vector<double> valve(16, 1.0);
  servo.tick(s.view(), RigCommand{}, valve);
  for (double v : valve) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(servo.mode(), ServoMode::Off);
}

TEST(ServoController, ArmingIsBumplessAtAnyPose) {
  ServoController servo(sim_rig());
  Sensors s;
  // Table 1 displaced 5 mm in X (both X actuators extended), at rest.
  s.l[4] = s.l[5] = 0.005;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  servo.arm();
  servo.tick(s.view(), RigCommand{}, valve);
  for (double v : valve) EXPECT_NEAR(v, 0.0, 1e-12);
  EXPECT_EQ(servo.mode(), ServoMode::Hold);
}

TEST(ServoController, HoldPullsTheTableBackAlongTheRightActuators) {
  auto rig = sim_rig();
  ServoController servo(rig);
  Sensors s;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  servo.arm();
  s.l[4] = s.l[5] = 0.001;  // table 1 drifted +1 mm in X
  servo.tick(s.view(), RigCommand{}, valve);
  const double kp = rig.servo.gains[0].kp;
  EXPECT_NEAR(valve[4], -kp * 0.001, 1e-6);
  EXPECT_NEAR(valve[5], -kp * 0.001, 1e-6);
  for (int i : {0, 1, 2, 3, 6, 7}) EXPECT_NEAR(valve[static_cast<std::size_t>(i)], 0.0, 1e-9);
}

TEST(ServoController, ForceBalanceOpposesTheInternalPressure) {
  auto rig = sim_rig();
  ServoController servo(rig);
  Sensors s;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  servo.arm();
  // A load-pressure pattern that makes no platform wrench: a column of the projector N.
  const auto& n = servo.kinematics(0).internal;
  ActuatorVector fight = n.col(0) * 1e6;  // a load-pressure pattern that makes no wrench
  for (int i = 0; i < 8; ++i) s.p[static_cast<std::size_t>(i)] = fight(i);
  servo.tick(s.view(), RigCommand{}, valve);
  double dot = 0.0;
  for (int i = 0; i < 8; ++i) dot += valve[static_cast<std::size_t>(i)] * fight(i);
  EXPECT_LT(dot, 0.0) << "the correction must reduce the fight";
  // And it moves nothing: the command lies in the null space, J^T u = 0.
  ActuatorVector u(8);
  for (int i = 0; i < 8; ++i) u(i) = valve[static_cast<std::size_t>(i)];
  EXPECT_LT((servo.kinematics(0).jacobian.transpose() * u).norm(), 1e-9);
  EXPECT_NEAR(servo.telemetry(0).internal_pressure_pa, fight.cwiseAbs().maxCoeff(), 1e-3);
}

TEST(ServoController, DriveFadesInFromHoldAndOutAgain) {
  ArmedServo a(0.1);
  auto& [s, valve, servo] = a;
  RigCommand cmd{};
  cmd[0].q(0) = 0.02;
  servo.start_drive();
  servo.tick(s.view(), cmd, valve);
  EXPECT_NEAR(servo.telemetry(0).q_ref(0), 0.0, 1e-9) << "fade starts at the hold pose";
  for (int i = 0; i < 50; ++i) servo.tick(s.view(), cmd, valve);
  EXPECT_NEAR(servo.telemetry(0).q_ref(0), 0.01, 5e-4) << "half way: half the offset";
  for (int i = 0; i < 60; ++i) servo.tick(s.view(), cmd, valve);
  EXPECT_DOUBLE_EQ(servo.telemetry(0).q_ref(0), 0.02);
  servo.fade_out();
  for (int i = 0; i < 101; ++i) servo.tick(s.view(), cmd, valve);
  EXPECT_EQ(servo.mode(), ServoMode::Hold);
  EXPECT_NEAR(servo.telemetry(0).q_ref(0), 0.0, 1e-12);
}

TEST(ServoController, AStopDuringTheFadeInContinuesFromTheSameBlend) {
  ArmedServo a(0.1);
  auto& [s, valve, servo] = a;
  RigCommand cmd{};
  cmd[0].q(0) = 0.02;
  for (int stop_at : {30, 75}) {
    servo.disarm();
    servo.tick(s.view(), RigCommand{}, valve);
    servo.arm();
    servo.start_drive();
    for (int i = 0; i <= stop_at; ++i) servo.tick(s.view(), cmd, valve);
    const double before = servo.telemetry(0).q_ref(0);
    servo.fade_out();
    servo.tick(s.view(), cmd, valve);
    // One tick of a 100-tick raised cosine moves the blend by at most pi/200 of the offset.
    EXPECT_NEAR(servo.telemetry(0).q_ref(0), before, 0.02 * std::numbers::pi / 200 + 1e-12)
        << "stopped at tick " << stop_at;
  }
}

TEST(ServoController, AbortRampsValvesToNullThenOff) {
  ServoController servo(sim_rig());
  Sensors s;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  servo.arm();
  s.l[4] = s.l[5] = 0.01;
  servo.tick(s.view(), RigCommand{}, valve);
  const double before = std::abs(valve[4]);
  ASSERT_GT(before, 0.0);
  servo.abort();
  servo.tick(s.view(), RigCommand{}, valve);
  double previous = std::abs(valve[4]);
  EXPECT_LE(previous, before);
  const int ramp_ticks = static_cast<int>(ServoController::kAbortRampS * 1000);
  for (int i = 0; i < ramp_ticks; ++i) {
    servo.tick(s.view(), RigCommand{}, valve);
    EXPECT_LE(std::abs(valve[4]), previous + 1e-15);
    previous = std::abs(valve[4]);
  }
  EXPECT_EQ(servo.mode(), ServoMode::Off);
  servo.tick(s.view(), RigCommand{}, valve);
  EXPECT_EQ(valve[4], 0.0);
}

TEST(ServoController, AbortOfAMovingTableRampsWhatTheValvesDidWithoutAJump) {
  // Table 1 follows a command 50 mm out at 0.2 m/s. Aborting must not fall back to the arm
  // pose (kp x -50 mm = -0.6 valve at once, reversing the table): it ramps the last command.
  ArmedServo a(0.01);
  auto& [s, valve, servo] = a;
  RigCommand cmd{};
  cmd[0].q(0) = 0.05;
  cmd[0].v(0) = 0.2;
  servo.start_drive();
  for (int i = 0; i < 20; ++i) {
    s.l[4] = s.l[5] = 0.05 + 0.2e-3 * i;  // the table moves with the command
    cmd[0].q(0) = s.l[4];
    servo.tick(s.view(), cmd, valve);
  }
  ASSERT_EQ(servo.mode(), ServoMode::Drive);
  const double before = valve[4];
  ASSERT_GT(before, 0.05);
  servo.abort();
  double previous = before;
  const int ramp_ticks = static_cast<int>(ServoController::kAbortRampS * 1000);
  for (int i = 0; i < ramp_ticks; ++i) {
    if (i == ramp_ticks / 2) servo.abort();  // a second abort keeps ramping, never restarts
    servo.tick(s.view(), cmd, valve);
    EXPECT_GE(valve[4], 0.0) << "tick " << i << ": the command reversed";
    EXPECT_LE(valve[4], previous + 1e-15) << "tick " << i;
    EXPECT_LE(previous - valve[4], 2.5 * before / ramp_ticks) << "tick " << i << ": a jump";
    previous = valve[4];
  }
  EXPECT_EQ(servo.mode(), ServoMode::Off);
}

TEST(ServoController, OneNonFiniteSampleDoesNotOutliveArming) {
  ServoController servo(sim_rig());
  Sensors s;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  s.l[0] = std::numeric_limits<double>::quiet_NaN();  // one bad displacement sample
  s.a[4] = std::numeric_limits<double>::quiet_NaN();  // and a bad accelerometer one
  servo.tick(s.view(), RigCommand{}, valve);
  s.l[0] = 0.0;
  s.a[4] = 0.0;
  for (int i = 0; i < 10; ++i) servo.tick(s.view(), RigCommand{}, valve);
  EXPECT_TRUE(servo.telemetry(0).v.allFinite());
  servo.arm();
  s.l[4] = s.l[5] = 0.001;
  servo.tick(s.view(), RigCommand{}, valve);
  for (double v : valve) ASSERT_TRUE(std::isfinite(v));
  EXPECT_LT(valve[4], 0.0) << "the hold pulls the table back: the loop works";
}

TEST(ServoController, ClampsToTheValveLimit) {
  ServoController servo(sim_rig());
  Sensors s;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  servo.arm();
  s.l[4] = s.l[5] = 1.0;  // absurd error
  servo.tick(s.view(), RigCommand{}, valve);
  EXPECT_DOUBLE_EQ(valve[4], -1.0);
  EXPECT_DOUBLE_EQ(valve[5], -1.0);
}

/// Valve commands of table 1 over a commanded vertical reversal, -vmax to +vmax at a constant
/// acceleration, on frozen sensors, for the rig's friction compensation of `coulomb_n`.
std::vector<std::vector<double>> valves_over_a_vertical_reversal(double coulomb_n, double vmax,
                                                                 double accel) {
  auto rig = ArmedServo::with_ramp(0.0);
  rig.servo.friction_compensation.coulomb_n = coulomb_n;
  ServoController servo(rig);
  Sensors s;
  std::vector<double> valve(16, 0.0);
  servo.tick(s.view(), RigCommand{}, valve);
  servo.arm();
  servo.start_drive();
  const double dt = 1.0 / rig.fs_hz;
  const auto ticks = static_cast<int>(std::lround(2.0 * vmax / accel / dt));
  std::vector<std::vector<double>> out;
  for (int k = 0; k < ticks; ++k) {
    RigCommand cmd{};
    cmd[0].v(2) = -vmax + accel * dt * (k + 0.5);  // the midpoint of tick k's interval
    cmd[0].a(2) = accel;
    servo.tick(s.view(), cmd, valve);
    out.push_back(valve);
  }
  return out;
}

TEST(ServoController, FrictionCompensationGivesTheOilOfTheFrictionsReversalAndNothingElse) {
  // The vertical actuators' commands differ by u_f = c / v0 Fc s'(v) a (servo_controller.hpp):
  // over the reversal its integral is c / v0 Fc (s(vmax) - s(-vmax)), the oil that changes the
  // chambers' pressure difference by 2 Fc / A, in valve units.
  const auto rig = sim_rig();
  const double fc = 500.0, vmax = 0.02, accel = 0.2;
  const auto off = valves_over_a_vertical_reversal(0.0, vmax, accel);
  const auto on = valves_over_a_vertical_reversal(fc, vmax, accel);
  ASSERT_EQ(off.size(), on.size());
  const auto& act = rig.actuator;
  const double area = act.area_m2;
  const double volume = act.hose_volume_m3 + area * 0.5 * rig.tables[0].actuators[0].stroke_m;
  const double compliance = volume / (2.0 * rig.hydraulics.bulk_modulus_pa * area * area);
  const double v0 = act.valve.rated_flow_lpm / 60000.0 /
                    std::sqrt(act.valve.rated_pressure_drop_pa) *
                    std::sqrt(rig.hydraulics.supply_pressure_pa) / area;
  const double vs = rig.servo.friction_compensation.smoothing_mps;
  const double swing = 2.0 * vmax / std::sqrt(vmax * vmax + vs * vs);  // s(vmax) - s(-vmax)
  const double expected = compliance / v0 * fc * swing;
  const double dt = 1.0 / rig.fs_hz;
  for (std::size_t i = 0; i < 8; ++i) {
    double integral = 0.0, peak = 0.0;
    for (std::size_t k = 0; k < on.size(); ++k) {
      integral += (on[k][i] - off[k][i]) * dt;
      peak = std::max(peak, std::abs(on[k][i] - off[k][i]));
    }
    if (i < 4) {  // T1_Z1..Z4: all four along z
      EXPECT_NEAR(integral, expected, 0.01 * expected) << "actuator " << i;
      // Its peak, at v = 0: c / v0 Fc a / vs.
      EXPECT_NEAR(peak, compliance / v0 * fc * accel / vs, 0.01 * peak) << "actuator " << i;
    } else {
      EXPECT_EQ(integral, 0.0) << "actuator " << i << " is not commanded to move";
      EXPECT_EQ(peak, 0.0) << "actuator " << i;
    }
  }
  // Table 2 was not commanded: no compensation there either.
  for (std::size_t k = 0; k < on.size(); ++k) {
    for (std::size_t i = 8; i < 16; ++i) EXPECT_EQ(on[k][i], off[k][i]);
  }
}

TEST(ServoController, FrictionCompensationIsNothingWithoutAReversal) {
  // At a steady 0.05 m/s (25 times vs) the feed-forward is below 1e-3 of its peak.
  auto rig = ArmedServo::with_ramp(0.0);
  rig.servo.friction_compensation.coulomb_n = 500.0;
  ServoController on(rig);
  rig.servo.friction_compensation.coulomb_n = 0.0;
  ServoController off(rig);
  Sensors s;
  std::vector<double> v_on(16, 0.0), v_off(16, 0.0);
  for (ServoController* c : {&on, &off}) {
    c->tick(s.view(), RigCommand{}, c == &on ? v_on : v_off);
    c->arm();
    c->start_drive();
  }
  RigCommand cmd{};
  cmd[0].v(2) = 0.05;
  cmd[0].a(2) = 0.2;
  on.tick(s.view(), cmd, v_on);
  off.tick(s.view(), cmd, v_off);
  const double vs = rig.servo.friction_compensation.smoothing_mps;
  const double peak = on.model().friction_valve[0](0) * 500.0 * 0.2 / vs;
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LT(std::abs(v_on[i] - v_off[i]), 1e-3 * peak);
}

}  // namespace
}  // namespace shake::control::servo::servo_controller_test
