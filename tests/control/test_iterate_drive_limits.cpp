// Pre-run drive limit check on the shipped rig, against closed-form peaks of sine drives.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/load.hpp"
#include "control/iterate/drive_limits.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::iterate::iterate_drive_limits_test {
namespace {

constexpr double kPi = std::numbers::pi;

using test::shipped_rig;

/// A sine of amplitude a at f on channel `channel` (0 = X1), over whole periods at 1 kHz.
TimeSignals sine_drive(Eigen::Index channel, double a, double f_hz, Eigen::Index samples = 4000) {
  TimeSignals d = TimeSignals::Zero(samples, 6);
  for (Eigen::Index i = 0; i < samples; ++i) {
    d(i, channel) = a * std::sin(2.0 * kPi * f_hz * static_cast<double>(i) / 1000.0);
  }
  return d;
}

const LimitItem& find(const LimitReport& r, const std::string& channel, LimitQuantity q) {
  for (const LimitItem& i : r.items) {
    if (i.channel == channel && i.quantity == q) return i;
  }
  throw std::runtime_error("no item " + channel);
}

TEST(IterateDriveLimits, NoLoadValveVelocity) {
  const DriveLimits limits(shipped_rig());
  // v0 = (Q_rated / sqrt(dP_rated)) sqrt(Ps) / A
  const double v0 = (400.0 / 60000.0) / std::sqrt(7e6) * std::sqrt(25e6) / 0.0075;
  EXPECT_NEAR(limits.no_load_velocity_mps(), v0, 1e-12);
}

TEST(IterateDriveLimits, SinePeaksMatchTheirClosedForms) {
  const DriveLimits limits(shipped_rig());
  const double a = 0.02;
  const double f = 2.0;
  const LimitReport r = limits.check(sine_drive(0, a, f));
  EXPECT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.fit_scale, 1.0);
  const double w = 2.0 * kPi * f;
  const double h = 1e-3;
  // Central differences of a sine are exact up to sin(wh)/(wh) and (2 - 2 cos wh)/(wh)^2.
  const double v = a * std::sin(w * h) / h;
  const double acc_g = a * (2.0 - 2.0 * std::cos(w * h)) / (h * h) / 9.80665;
  EXPECT_NEAR(find(r, "X1", LimitQuantity::Displacement).peak, a, 1e-12);
  EXPECT_NEAR(find(r, "X1", LimitQuantity::Velocity).peak, v, 1e-12);
  EXPECT_NEAR(find(r, "X1", LimitQuantity::Acceleration).peak, acc_g, 1e-12);
  const LimitItem& valve = find(r, "T1_X1", LimitQuantity::ValveCommand);
  EXPECT_NEAR(valve.peak, v / limits.no_load_velocity_mps(), 1e-12);
  EXPECT_NEAR(valve.margin_percent, (0.95 - valve.peak) / 0.95 * 100.0, 1e-9);
  EXPECT_DOUBLE_EQ(find(r, "T1_Z1", LimitQuantity::ValveCommand).peak, 0.0);  // X moves no Z
  EXPECT_DOUBLE_EQ(find(r, "T2_X1", LimitQuantity::ValveCommand).peak, 0.0);  // other table
  EXPECT_DOUBLE_EQ(find(r, "Y2", LimitQuantity::Velocity).peak, 0.0);
}

TEST(IterateDriveLimits, ExcessiveDisplacementIsNamedWithItsMargin) {
  const DriveLimits limits(shipped_rig());
  const LimitReport r = limits.check(sine_drive(3, 0.15, 0.5));  // X2 at 150 mm, limit 100 mm
  EXPECT_FALSE(r.ok());
  const auto over = r.exceeded();
  ASSERT_EQ(over.size(), 1u);
  EXPECT_EQ(over[0].channel, "X2");
  EXPECT_EQ(over[0].quantity, LimitQuantity::Displacement);
  EXPECT_NEAR(over[0].margin_percent, -50.0, 1e-9);
  EXPECT_NEAR(r.fit_scale, 0.10 / 0.15, 1e-12);
  EXPECT_NE(r.describe().find("X2 displacement 0.15 m > 0.1 m (margin -50.0 %)"), std::string::npos)
      << r.describe();
}

TEST(IterateDriveLimits, VelocityAndValveCommandLimitTheScale) {
  config::RigConfig rig = shipped_rig();
  rig.limits.valve_command = 0.3;
  const DriveLimits limits(rig);
  const double a = 0.08;
  const double f = 2.0;
  const LimitReport r = limits.check(sine_drive(2, a, f));  // Z1: limits 0.08 m, 0.6 m/s
  const double v = a * std::sin(2.0 * kPi * f * 1e-3) / 1e-3;
  const double valve = v / limits.no_load_velocity_mps();
  EXPECT_TRUE(find(r, "Z1", LimitQuantity::Velocity).exceeded());
  for (const char* name : {"T1_Z1", "T1_Z2", "T1_Z3", "T1_Z4"}) {
    EXPECT_TRUE(find(r, name, LimitQuantity::ValveCommand).exceeded()) << name;
  }
  EXPECT_NEAR(r.fit_scale, std::min(0.6 / v, 0.3 / valve), 1e-12);
  const LimitReport scaled = limits.check(sine_drive(2, a * r.fit_scale * (1 - 1e-9), f));
  EXPECT_TRUE(scaled.ok()) << scaled.describe();
  EXPECT_THROW((void)limits.check(TimeSignals::Zero(100, 5)), std::invalid_argument);
}

}  // namespace
}  // namespace shake::control::iterate::iterate_drive_limits_test
