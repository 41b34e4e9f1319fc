// The safety monitor's tests one by one, against closed forms: the parity of the shipped
// layout, the complementary observer, the valve's flow, the stroke guard's stopping point, the
// supply's expected stage, the ADC's full scale.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "control/safety/flow_check.hpp"
#include "control/safety/kinematic_observer.hpp"
#include "control/safety/parity_check.hpp"
#include "control/safety/sensor_checks.hpp"
#include "control/safety/stroke_guard.hpp"
#include "control/safety/supply_guard.hpp"
#include "control/servo/table_kinematics.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::safety::safety_checks_test {
namespace {

using servo::ActuatorVector;
using servo::Vector6;

servo::TableKinematics shipped_table() {
  return servo::TableKinematics::from_config(test::shipped_rig().tables[0]);
}

TEST(SafetyParity, ARigidMotionLeavesNoResidual) {
  const auto k = shipped_table();
  ParityCheck p;
  p.configure(k, 0.0);  // no filter: the residual of this tick
  Vector6 q;
  q << 0.05, -0.03, 0.02, 0.004, -0.006, 0.01;
  const ActuatorVector l = k.jacobian * q;
  p.update(l.data());
  for (int i = 0; i < k.actuators; ++i) EXPECT_NEAR(p.residual(i), 0.0, 1e-15);
  EXPECT_NEAR(p.explain().error, 0.0, 1e-14);
}

TEST(SafetyParity, OneBadSensorIsSizedExactlyAndKnownToWithinItsGroupOfFour) {
  // The shipped layout: 4 vertical actuators for z, roll, pitch and 4 horizontal ones for x,
  // y, yaw, one redundancy each: N has two directions, N_jj = 1/4 for every sensor.
  const auto k = shipped_table();
  for (int i = 0; i < k.actuators; ++i) EXPECT_NEAR(k.internal(i, i), 0.25, 1e-12);
  Vector6 q;
  q << 0.02, 0.01, -0.01, 0.001, 0.002, -0.003;
  for (int bad = 0; bad < k.actuators; ++bad) {
    ParityCheck p;
    p.configure(k, 0.0);
    ActuatorVector l = k.jacobian * q;
    l(bad) += 5e-3;
    p.update(l.data());
    const auto e = p.explain();
    EXPECT_NEAR(std::abs(e.error), 5e-3, 1e-12) << "b_j = r_j / N_jj for sensor " << bad;
    const std::uint32_t group = bad < 4 ? 0x0Fu : 0xF0u;  // Z1..Z4 | X1 X2 Y1 Y2
    EXPECT_EQ(e.candidates, group) << "sensor " << bad;
    EXPECT_TRUE((e.candidates >> e.sensor) & 1u);
  }
}

TEST(SafetyParity, SixActuatorsHaveNoRedundancy) {
  auto rig = test::shipped_rig();
  auto& acts = rig.tables[0].actuators;
  acts.erase(acts.begin() + 3);  // Z4
  acts.erase(acts.begin() + 4);  // X2: 3 vertical, 1 along x, 2 along y: rank 6, m = 6
  const auto k = servo::TableKinematics::from_config(rig.tables[0]);
  ParityCheck p;
  p.configure(k, 0.0);
  const ActuatorVector l = ActuatorVector::Constant(6, 0.01);
  p.update(l.data());
  for (int i = 0; i < 6; ++i) EXPECT_FALSE(p.redundant(i));
  EXPECT_EQ(p.explain().sensor, -1);
}

TEST(SafetyParity, TheResidualIsLowPassedAsConfigured) {
  const auto k = shipped_table();
  ParityCheck p;
  const double alpha = 0.9;
  p.configure(k, alpha);
  ActuatorVector l = ActuatorVector::Zero(8);
  p.update(l.data());
  l(5) = 1e-3;
  for (int n = 1; n <= 10; ++n) {
    p.update(l.data());
    EXPECT_NEAR(std::abs(p.explain().error), 1e-3 * (1 - std::pow(alpha, n)), 1e-15) << n;
  }
}

TEST(SafetyKinematicObserver, ConsistentSensorsLeaveOnlyTheDiscretisation) {
  KinematicObserver o;
  o.configure(1.0, 1000.0);
  const double w = 2 * std::numbers::pi * 2.0, amp = 0.02;
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    const double t = i / 1000.0;
    // From rest (the observer starts at rest at its first LVDT reading).
    o.update(amp * (1 - std::cos(w * t)), amp * w * w * std::cos(w * t));
    worst = std::max(worst, std::abs(o.innovation()));
  }
  EXPECT_LT(worst, 2e-6) << "20 mm at 2 Hz";
  EXPECT_NEAR(o.velocity(), amp * w * std::sin(w * 4.999), 2e-4);
}

TEST(SafetyKinematicObserver, AnAccelerometerBiasShowsAsBOverOmegaSquared) {
  KinematicObserver o;
  const double f = 1.0, b = 0.1 * 9.80665;
  o.configure(f, 1000.0);
  for (int i = 0; i < 10000; ++i) o.update(0.0, b);
  const double w = 2 * std::numbers::pi * f;
  EXPECT_NEAR(o.innovation(), -b / (w * w), 0.01 * b / (w * w));
}

TEST(SafetyKinematicObserver, AnLvdtBiasStepJumpsByTheBiasThenFades) {
  KinematicObserver o;
  o.configure(1.0, 1000.0);
  for (int i = 0; i < 1000; ++i) o.update(0.0, 0.0);
  EXPECT_NEAR(o.update(5e-3, 0.0), 5e-3, 1e-12);
  for (int i = 0; i < 1500; ++i) o.update(5e-3, 0.0);
  EXPECT_LT(std::abs(o.innovation()), 0.05 * 5e-3) << "absorbed within ~1.5 s at 1 Hz";
}

TEST(SafetyFlow, TheSpoolFollowsTheSecondOrderStepResponse) {
  const auto rig = test::shipped_rig();
  FlowCheck f;
  f.configure(FlowConstants::from_config(rig, 0.25), 0.0, 0.95);
  const double w = 2 * std::numbers::pi * rig.actuator.valve.natural_frequency_hz;
  const double z = rig.actuator.valve.damping_ratio, wd = w * std::sqrt(1 - z * z);
  for (int k = 1; k <= 10; ++k) {
    f.update(0.5, 0.0, 25e6, 0.0);
    const double t = k * 1e-3;
    const double exact =
        0.5 * (1 - std::exp(-z * w * t) *
                       (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
    EXPECT_NEAR(f.spool(), exact, 1e-9) << "t = " << t;
  }
}

TEST(SafetyFlow, SteadyMotionObeysTheOrificeLaw) {
  const auto rig = test::shipped_rig();
  const auto c = FlowConstants::from_config(rig, 0.25);
  FlowCheck f;
  f.configure(c, 0.0, 0.95);
  const double u = 0.3, ps = 25e6, pl = 4e6;
  // Kq = Q_rated / sqrt(dp_rated): 400 L/min at 7 MPa.
  const double kq = 400.0 / 60000.0 / std::sqrt(7e6);
  const double v = (kq * u * std::sqrt(ps - pl) - c.leakage * pl) / 0.0075;
  for (int i = 0; i < 200; ++i) f.update(u, pl, ps, v);
  EXPECT_NEAR(f.residual(), 0.0, 1e-9);
  EXPECT_NEAR(f.expected(), v, 1e-9);
  FlowCheck stuck;  // a piston that does not move while its valve is open
  stuck.configure(c, 0.0, 0.95);
  for (int i = 0; i < 200; ++i) stuck.update(u, pl, ps, 0.0);
  EXPECT_NEAR(stuck.residual(), -v, 1e-9);
  // Opening against the load: the drop is Ps + pL.
  FlowCheck back;
  back.configure(c, 0.0, 0.95);
  for (int i = 0; i < 200; ++i) back.update(-u, pl, ps, 0.0);
  EXPECT_NEAR(back.expected(), (-kq * u * std::sqrt(ps + pl) - c.leakage * pl) / 0.0075, 1e-9);
}

// A valve 30 % slower than its datasheet (safety.plausibility.valve_bandwidth_tolerance): the
// flow check's residual against the datasheet's model stays within the spread it allows for
// that; a valve that follows the model exactly leaves a residual of nothing.
TEST(SafetyFlow, AValveAtTheSlowEndOfItsBandwidthStaysWithinTheSpreadAllowedForIt) {
  const auto rig = test::shipped_rig();
  ASSERT_DOUBLE_EQ(rig.safety.plausibility.valve_bandwidth_tolerance, 0.3);
  auto slow_rig = rig;
  slow_rig.actuator.valve.natural_frequency_hz *= 0.7;
  slow_rig.safety.plausibility.valve_bandwidth_tolerance = 0.0;
  const double alpha = std::exp(-2 * std::numbers::pi * 20.0 / 1000.0);  // flow_filter_hz
  FlowCheck check, truth;
  check.configure(FlowConstants::from_config(rig, 0.25), alpha, 0.95);
  // The slow valve's own model, its expected velocity as the piston's: what it really does.
  truth.configure(FlowConstants::from_config(slow_rig, 0.25), 0.0, 0.95);
  double worst = 0, spread = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    const double u = 0.3 * std::sin(2 * std::numbers::pi * 12.0 * t) +
                     0.1 * std::sin(2 * std::numbers::pi * 40.0 * t);
    truth.update(u, 4e6, 25e6, 0.0);
    const double v = truth.expected();
    const double r = check.update(u, 4e6, 25e6, v);
    if (k > 200) {
      worst = std::max(worst, std::abs(r) - check.bandwidth_spread());
      spread = std::max(spread, check.bandwidth_spread());
    }
  }
  EXPECT_GT(spread, 0.02) << "12 and 40 Hz commands: the two spools part by tens of mm/s";
  EXPECT_LT(worst, 0.05 * spread) << "the residual is the spread, give or take the filter";
}

TEST(SafetyFlow, CompressingTheOilTakesItsShareOfTheFlow) {
  const auto rig = test::shipped_rig();
  const auto c = FlowConstants::from_config(rig, 0.25);
  // Vt = 2 hoses + A stroke, over 4 beta.
  EXPECT_NEAR(c.compliance, (2 * 1e-3 + 0.0075 * 0.25) / (4 * 0.7e9), 1e-20);
  FlowCheck f;
  f.configure(c, 0.0, 0.95);
  const double rate = 1e9;  // Pa/s, with the valve closed and the piston still
  for (int i = 0; i < 100; ++i) f.update(0.0, rate * i / 1000.0, 25e6, 0.0);
  EXPECT_NEAR(f.expected(), (-c.leakage * rate * 0.099 - c.compliance * rate) / 0.0075, 1e-9);
}

/// A small random valve command (identification-noise level: a few % of the opening), as the
/// servo gives, and the flow velocity its spool gives with the load pressure at 0.
std::vector<double> small_random_command(int n) {
  std::mt19937 rng(3);
  std::normal_distribution<double> step(0.0, 0.004);
  std::vector<double> u(static_cast<std::size_t>(n));
  double x = 0;
  for (auto& v : u) v = x = 0.98 * x + step(rng);  // a random walk pulled back to null
  return u;
}

TEST(SafetyFlow, TheResponseSlopeIsTheFlowGainErrorOfAHealthyValve) {
  const auto rig = test::shipped_rig();
  const auto c = FlowConstants::from_config(rig, 0.25);
  const auto u = small_random_command(2000);
  for (double error : {-0.2, 0.0, 0.15}) {
    FlowCheck model, f;  // unfiltered: `model` gives the exact flow velocity of the command
    model.configure(c, 0.0, 0.95);
    f.configure(c, 0.0, 0.95);
    for (double cmd : u) {
      model.update(cmd, 0.0, 25e6, 0.0);
      f.update(cmd, 0.0, 25e6, (1 + error) * model.expected());
    }
    EXPECT_NEAR(f.response_slope(), error, 1e-9);
    EXPECT_GT(f.response_excitation(), 1e-3) << "a few mm/s of flow velocity";
  }
}

TEST(SafetyFlow, AStuckSpoolHasAResponseSlopeOfMinusOne) {
  const auto rig = test::shipped_rig();
  const auto c = FlowConstants::from_config(rig, 0.25);
  const auto u = small_random_command(2000);
  FlowCheck stuck_spool, f;  // the actuator moves at the flow of a spool stuck at 1 %
  stuck_spool.configure(c, 0.0, 0.95);
  f.configure(c, 0.0, 0.95);
  for (double cmd : u) {
    stuck_spool.update(0.01, 0.0, 25e6, 0.0);
    f.update(cmd, 0.0, 25e6, stuck_spool.expected());
  }
  EXPECT_NEAR(f.response_slope(), -1.0, 1e-6);
  FlowCheck still;  // no command change, nothing to judge
  still.configure(c, 0.0, 0.95);
  for (int i = 0; i < 2000; ++i) still.update(0.01, 0.0, 25e6, 0.0);
  EXPECT_LT(still.response_excitation(), 1e-9);
}

TEST(SafetyStroke, TheStoppingPointIsReactionPlusTheLongerOfSpringAndBraking) {
  auto rig = test::shipped_rig();
  auto& s = rig.safety.stroke;
  s.velocity_filter_hz = 1000;  // beyond Nyquist of nothing: alpha = exp(-2 pi) ~ 0.002
  StrokeGuard g(rig);
  const double w = 2 * std::numbers::pi * s.oil_column_hz;
  for (double v : {0.2, 0.8, 1.5}) {
    for (int i = 0; i < 20; ++i) g.update(4, 0.09, v);
    const double expected =
        0.09 + v * s.reaction_s + std::max(v / w, v * v / (2 * s.deceleration_mps2));
    EXPECT_NEAR(g.stop_position(4), expected, 1e-6) << v;
  }
  EXPECT_NEAR(g.line(4), 0.125 - s.margin_m, 1e-15);
}

TEST(SafetyStroke, OnlyOutwardMotionTrips) {
  auto rig = test::shipped_rig();
  StrokeGuard g(rig);
  const auto settle = [&](double x, double v) {
    for (int i = 0; i < 200; ++i) g.update(4, x, v);
  };
  settle(0.11, 0.8);  // 0.8 m/s outward at 110 mm: 12.3 mm more, beyond the 120 mm line
  EXPECT_TRUE(g.tripped(4));
  settle(0.11, -0.8);  // the same inward
  EXPECT_FALSE(g.tripped(4));
  settle(-0.11, -0.8);  // outward at the other end
  EXPECT_TRUE(g.tripped(4));
  settle(0.121, 0.0);  // at rest beyond the line: may be armed and driven back
  EXPECT_FALSE(g.tripped(4));
  settle(0.121, -0.05);
  EXPECT_FALSE(g.tripped(4));
  settle(0.123, 0.0);  // past halfway from the line to the end stop: trips whatever its speed
  EXPECT_TRUE(g.tripped(4));
  settle(0.05, 0.8);  // far from the end
  EXPECT_FALSE(g.tripped(4));
}

TEST(SafetySupply, TheExpectedStageRisesAtHalfTheRampRateAndFallsAtOnce) {
  const auto rig = test::shipped_rig();  // 25 MPa, ramp 1 s: 25 MPa/s
  SupplyGuard g(rig);
  g.update(0.0, 0.0);
  EXPECT_FALSE(g.low()) << "nothing asked";
  EXPECT_EQ(g.stage(), SupplyStage::Off);
  for (int i = 0; i < 100; ++i) g.update(25e6 * i / 1000.0, 25e6);  // the pump at its rate
  EXPECT_NEAR(g.threshold(), 0.85 * 12.5e6 * 0.1, 1.0) << "expected 1.25 MPa after 0.1 s";
  EXPECT_FALSE(g.low());
  for (int i = 0; i < 2000; ++i) g.update(25e6, 25e6);
  EXPECT_EQ(g.stage(), SupplyStage::High);
  g.update(21.3e6, 25e6);
  EXPECT_FALSE(g.low()) << "85 % of 25 MPa is 21.25";
  g.update(21.2e6, 25e6);
  EXPECT_TRUE(g.low());
  g.update(std::numeric_limits<double>::quiet_NaN(), 25e6);
  EXPECT_TRUE(g.low()) << "unreadable counts as lost";
  g.update(1.3e6, 25e6);
  EXPECT_EQ(g.stage(), SupplyStage::Off) << "not high at 1.3 MPa";
  g.update(5e6, 5e6);
  EXPECT_EQ(g.stage(), SupplyStage::Low);
  EXPECT_FALSE(g.low()) << "the target fell to the low stage: expected at once";
}

TEST(SafetySensors, TheAdcsFullScaleIsSaturationAndOneStepBelowIsNot) {
  const auto rig = test::shipped_rig();
  SensorChecks s(rig);
  std::array<double, 16> d{}, p{}, a{};
  const double q = 0.2 / 32768;  // LVDT: 0.2 m over 16 bits
  d[3] = 0.2 - q;                // the top code
  d[4] = 0.2 - 2 * q;            // one step below
  d[5] = -0.2;                   // the bottom code
  p[6] = 30e6 - 30e6 / 32768;
  a[7] = std::numeric_limits<double>::quiet_NaN();
  s.update(d, p, a);
  EXPECT_TRUE(s.saturated(0, 3));
  EXPECT_FALSE(s.saturated(0, 4));
  EXPECT_TRUE(s.saturated(0, 5));
  EXPECT_TRUE(s.saturated(1, 6));
  EXPECT_TRUE(s.invalid(2, 7));
  EXPECT_TRUE(s.out_of_range(3)) << "0.2 m is past the 0.125 m half stroke + 5 mm";
  EXPECT_FALSE(s.out_of_range(0));
  EXPECT_TRUE(s.suspect(3));
  EXPECT_FALSE(s.suspect(0));
}

TEST(SafetySensors, FiftyIdenticalReadingsAreFrozen) {
  const auto rig = test::shipped_rig();
  SensorChecks s(rig);
  std::array<double, 16> d{}, p{}, a{};
  for (int k = 0; k < 49; ++k) {
    for (int i = 0; i < 16; ++i) d[static_cast<std::size_t>(i)] = 1e-5 * ((k + i) % 3);
    d[2] = 0.0123;  // this one does not change
    s.update(d, p, a);
    EXPECT_FALSE(s.frozen(0, 2)) << k;
  }
  s.update(d, p, a);
  EXPECT_TRUE(s.frozen(0, 2));
  EXPECT_FALSE(s.frozen(0, 1));
  EXPECT_TRUE(s.frozen(1, 0)) << "the pressures here are all exactly 0";
}

}  // namespace
}  // namespace shake::control::safety::safety_checks_test
