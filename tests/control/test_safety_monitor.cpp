// The safety monitor as a whole on synthetic readings of a rig at rest: quiet when they agree,
// priorities between tests, a lying sensor named as a sensor fault (never an end of stroke),
// a parity group narrowed to one sensor by the kinematic test or named whole after the wait.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "control/safety/safety_monitor.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::safety::safety_monitor_test {
namespace {

/// A rig held still at a pose, read through noisy 16-bit sensors, with the servo holding.
class StillRig {
 public:
  explicit StillRig(const config::RigConfig& rig) : rig_(rig), servo_(rig), monitor_(rig) {
    n_ = rig.actuator_count();
    for (int t = 0; t < 2; ++t) {
      const auto k = servo::TableKinematics::from_config(rig.tables[static_cast<std::size_t>(t)]);
      servo::Vector6 q;
      q << 0.01 * (t + 1), -0.005, 0.002, 0.0, 0.0, 0.0;
      const servo::ActuatorVector l = k.jacobian * q;
      for (int j = 0; j < k.actuators; ++j) pose_[static_cast<std::size_t>(8 * t + j)] = l(j);
    }
  }
  /// One tick; `edit` may change the readings before the monitor sees them.
  template <class Edit>
  void tick(Edit&& edit) {
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      d_[k] = pose_[k] + noise(6e-6);
      p_[k] = 3.4e6 * (i % 8 < 4 ? 1 : 0) + noise(2e4);
      a_[k] = noise(2e-3);
    }
    supply_ = 25e6 + noise(2e4);
    edit(*this);
    const auto n = static_cast<std::size_t>(n_);
    servo_.tick({std::span<const double>(d_.data(), n), std::span<const double>(p_.data(), n),
                 std::span<const double>(a_.data(), n)},
                servo::RigCommand{}, std::span<double>(valve_.data(), n));
    Readings r;
    r.displacement_m = std::span<const double>(d_.data(), n);
    r.pressure_pa = std::span<const double>(p_.data(), n);
    r.acceleration_g = std::span<const double>(a_.data(), n);
    r.valve = std::span<const double>(applied_.data(), n);
    r.supply_pa = supply_;
    r.supply_target_pa = 25e6;
    r.estop_active = estop;
    monitor_.update(r, servo_);
    applied_ = valve_;
  }
  void tick() {
    tick([](StillRig&) {});
  }
  void arm() { servo_.arm(); }

  std::array<double, 32> d_{}, p_{}, a_{};
  double supply_ = 0;
  bool estop = false;
  SafetyMonitor& monitor() { return monitor_; }

 private:
  double noise(double rms) {  // uniform, deterministic: +-sqrt(3) rms
    seed_ = seed_ * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = static_cast<double>(seed_ >> 11) / 9007199254740992.0;
    return rms * std::sqrt(3.0) * (2 * u - 1);
  }
  config::RigConfig rig_;
  servo::ServoController servo_;
  SafetyMonitor monitor_;
  int n_ = 0;
  std::array<double, 32> pose_{}, valve_{}, applied_{};
  std::uint64_t seed_ = 12345;
};

TEST(SafetyMonitor, ReadingsThatAgreeTripNothing) {
  StillRig rig(test::shipped_rig());
  for (int i = 0; i < 50; ++i) rig.tick();
  rig.arm();
  for (int i = 0; i < 2000; ++i) {
    rig.tick();
    ASSERT_EQ(rig.monitor().trip(), nullptr)
        << fault_name(rig.monitor().trip()->code) << " at " << i;
    ASSERT_EQ(rig.monitor().warning(), nullptr);
  }
  EXPECT_TRUE(rig.monitor().at_rest());
  EXPECT_EQ(rig.monitor().supply_stage(), SupplyStage::High);
}

TEST(SafetyMonitor, TheEStopComesFirstAndANonFiniteReadingTripsAtOnce) {
  StillRig rig(test::shipped_rig());
  for (int i = 0; i < 50; ++i) rig.tick();
  rig.estop = true;
  rig.tick([](StillRig& r) { r.d_[9] = std::numeric_limits<double>::quiet_NaN(); });
  ASSERT_NE(rig.monitor().trip(), nullptr);
  EXPECT_EQ(rig.monitor().trip()->code, FaultCode::EStop);
  EXPECT_EQ(rig.monitor().trip()->action, config::TripAction::HydraulicsOff);
  Trip nan;
  nan.code = FaultCode::SensorInvalid;
  nan.actuator = 9;
  EXPECT_TRUE(rig.monitor().cause_present(nan)) << "both fail this tick";
  rig.estop = false;
  rig.tick([](StillRig& r) { r.d_[9] = std::numeric_limits<double>::quiet_NaN(); });
  ASSERT_NE(rig.monitor().trip(), nullptr);
  EXPECT_EQ(rig.monitor().trip()->code, FaultCode::SensorInvalid);
  EXPECT_EQ(rig.monitor().trip()->actuator, 9);
  rig.tick();
  EXPECT_FALSE(rig.monitor().cause_present(nan)) << "the reading is back";
}

TEST(SafetyMonitor, ASaturatedLvdtIsASensorFaultNeverAnEndOfStroke) {
  StillRig rig(test::shipped_rig());
  for (int i = 0; i < 50; ++i) rig.tick();
  rig.arm();
  for (int i = 0; i < 5; ++i) rig.tick();
  const double top = 0.2 - 0.2 / 32768;
  for (int i = 0; i < 10; ++i) {
    rig.tick([&](StillRig& r) { r.d_[4] = top; });
    if (const Trip* t = rig.monitor().trip()) {
      EXPECT_EQ(t->code, FaultCode::SensorSaturated);
      EXPECT_EQ(t->actuator, 4);
      EXPECT_EQ(t->sensor, 0);
      EXPECT_EQ(i, 4) << "after persistence_s (5 ticks)";
      return;
    }
  }
  ADD_FAILURE() << "never tripped";
}

TEST(SafetyMonitor, AnLvdtBiasStepIsNamedByItsOwnAccelerometer) {
  StillRig rig(test::shipped_rig());
  for (int i = 0; i < 300; ++i) rig.tick();
  rig.arm();
  for (int i = 0; i < 10; ++i) {
    rig.tick([](StillRig& r) { r.d_[2] += 5e-3; });  // T1_Z3
    if (const Trip* t = rig.monitor().trip()) {
      EXPECT_EQ(t->code, FaultCode::SensorImplausible);
      EXPECT_EQ(t->actuator, 2);
      EXPECT_EQ(t->candidates, 1u << 2) << "the group of four narrowed to one";
      return;
    }
  }
  ADD_FAILURE() << "never tripped";
}

TEST(SafetyMonitor, ADriftingLvdtIsNamedWithItsGroupOnceTheWaitIsOver) {
  // A bias that grows slowly leaves the complementary observer nothing to see (it follows the
  // LVDT at low frequency): the parity knows only that one of the four vertical LVDTs lies.
  StillRig rig(test::shipped_rig());
  for (int i = 0; i < 300; ++i) rig.tick();
  rig.arm();
  double bias = 0;
  int tick = 0;
  const int isolation = 80, persistence = 5;  // ticks: isolation_s, persistence_s at 1 kHz
  int failing_from = -1;
  for (; tick < 3000; ++tick) {
    bias += 1e-6;                                      // 1 mm/s
    rig.tick([&](StillRig& r) { r.d_[10] += bias; });  // T2_Z3
    if (failing_from < 0 && std::abs(rig.monitor().parity_error(1, 0)) >= 1e-3) failing_from = tick;
    if (rig.monitor().trip() != nullptr) break;
  }
  const Trip* t = rig.monitor().trip();
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->code, FaultCode::SensorImplausible);
  EXPECT_EQ(t->evidence, Evidence::Parity);
  EXPECT_EQ(t->sensor, 0);
  EXPECT_EQ(t->candidates, 0x0Fu << 8) << "T2_Z1..T2_Z4";
  EXPECT_TRUE((t->candidates >> t->actuator) & 1u);
  EXPECT_EQ(tick - failing_from, persistence - 1 + isolation - 1);
}

}  // namespace
}  // namespace shake::control::safety::safety_monitor_test
