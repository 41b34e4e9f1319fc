// SimBackend lifecycle and I/O: one plant tick per read/write cycle, null valves unless Active.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>

#include "config/load.hpp"
#include "hal/make_backend.hpp"
#include "hal/sim_backend.hpp"

namespace shake::hal::sim_backend_test {
namespace {

config::RigConfig rig(const char* name) {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + name);
}

CommandFrame command(int n, double value) {
  CommandFrame c;
  c.actuators = n;
  for (int i = 0; i < n; ++i) c.valve[static_cast<std::size_t>(i)] = value;
  return c;
}

TEST(SimBackend, UnconfiguredRefusesIo) {
  SimBackend b;
  EXPECT_EQ(b.state(), State::Unconfigured);
  SensorFrame f;
  EXPECT_EQ(b.read(f), IoStatus::Error);
  EXPECT_EQ(b.write(command(16, 0.0)), IoStatus::Error);
  EXPECT_TRUE(b.activate().has_value());
  EXPECT_EQ(b.state(), State::Unconfigured);
}

TEST(SimBackend, ConfigureBindsTheActuatorNamesInConfigOrder) {
  SimBackend b;
  const config::RigConfig r = rig("sim.yaml");
  ASSERT_FALSE(b.configure(r).has_value()) << b.last_error();
  EXPECT_EQ(b.state(), State::Inactive);
  ASSERT_EQ(b.actuator_names().size(), 16u);
  EXPECT_EQ(b.actuator_names()[0], "T1_Z1");
  EXPECT_EQ(b.actuator_names()[12], "T2_X1");
  SensorFrame f;
  EXPECT_EQ(b.read(f), IoStatus::Ok);
  EXPECT_EQ(f.actuators, 16);
  // Rest state: vertical actuators carry (4000 + 6500) kg * g over 4 -> dp = F / A.
  EXPECT_NEAR(f.pressure_pa[0], (4000 + 6500) * 9.80665 / 4 / 0.0075, 1e5);
  EXPECT_NEAR(f.pressure_pa[4], 0.0, 1e5);
  EXPECT_NEAR(f.supply_pressure_pa, 0.0, 1e5);  // hydraulics off
}

TEST(SimBackend, InactiveHoldsValvesAtNullActiveDrivesThem) {
  SimBackend b;
  ASSERT_FALSE(b.configure(rig("sim-bare.yaml")).has_value());
  b.set_supply_pressure_target(25e6);
  SensorFrame f;
  for (int k = 0; k < 1500; ++k) {  // pressure ramp (1 s) with a command that must be ignored
    ASSERT_EQ(b.read(f), IoStatus::Ok);
    ASSERT_EQ(b.write(command(16, 0.5)), IoStatus::Ok);
  }
  EXPECT_EQ(f.tick, 1499u);
  EXPECT_NEAR(f.supply_pressure_pa, 25e6, 1e5);
  EXPECT_LT(std::abs(f.displacement_m[4]), 1e-4);  // X actuator did not move
  for (double v : b.plant()->applied_valve()) EXPECT_EQ(v, 0.0);

  ASSERT_FALSE(b.activate().has_value());
  EXPECT_EQ(b.state(), State::Active);
  CommandFrame c = command(16, 0.0);
  c.valve[4] = c.valve[5] = 0.05;  // both X actuators of table 1 extend
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(b.read(f), IoStatus::Ok);
    ASSERT_EQ(b.write(c), IoStatus::Ok);
  }
  ASSERT_EQ(b.read(f), IoStatus::Ok);
  // Roughly Kq * 0.05 * sqrt(Ps) / A * 0.1 s = 8 mm.
  EXPECT_GT(f.displacement_m[4], 5e-3);
  EXPECT_NEAR(f.displacement_m[4], f.displacement_m[5], 1e-4);

  ASSERT_FALSE(b.deactivate().has_value());
  EXPECT_EQ(b.state(), State::Inactive);
  // Valves close within a few ms; the table, at ~0.08 m/s, stops on its oil column and rings
  // at the (lightly damped: a closed valve adds no damping) 22 Hz oil-column mode.
  const double at_release = b.plant()->elongation(4);
  for (int k = 0; k < 700; ++k) b.write(c);
  const double stopped = b.plant()->elongation(4);
  EXPECT_LT(stopped - at_release, 2e-3);
  for (int k = 0; k < 100; ++k) b.write(c);
  EXPECT_NEAR(b.plant()->elongation(4), stopped, 2e-5);
}

TEST(SimBackend, WrongFrameSizeIsAnErrorAndMovesNothing) {
  SimBackend b;
  ASSERT_FALSE(b.configure(rig("sim-bare.yaml")).has_value());
  ASSERT_FALSE(b.activate().has_value());
  EXPECT_EQ(b.write(command(8, 0.5)), IoStatus::Error);
  for (double v : b.plant()->applied_valve()) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(b.state(), State::Active);  // a caller's slip, not a rig failure
}

TEST(SimBackend, ConfigureIsRefusedWhileActiveAndWorksAgainAfterwards) {
  SimBackend b;
  ASSERT_FALSE(b.configure(rig("sim-bare.yaml")).has_value());
  ASSERT_FALSE(b.activate().has_value());
  EXPECT_TRUE(b.configure(rig("sim.yaml")).has_value());
  ASSERT_FALSE(b.deactivate().has_value());
  EXPECT_FALSE(b.configure(rig("sim.yaml")).has_value());
  EXPECT_TRUE(b.deactivate().has_value());  // not active
}

TEST(SimBackend, SameSeedSameFrames) {
  const config::RigConfig r = rig("sim.yaml");
  SimBackend a, b;
  ASSERT_FALSE(a.configure(r).has_value());
  ASSERT_FALSE(b.configure(r).has_value());
  a.set_supply_pressure_target(5e6);
  b.set_supply_pressure_target(5e6);
  SensorFrame fa, fb;
  for (int k = 0; k < 200; ++k) {
    a.read(fa);
    b.read(fb);
    // Field by field: the frame's padding after `actuators` is nobody's data (clang leaves it
    // as it finds it, so a memcmp of the whole frame compared garbage).
    ASSERT_EQ(fa.tick, fb.tick) << "tick " << k;
    ASSERT_EQ(std::memcmp(&fa.time_s, &fb.time_s, sizeof fa.time_s), 0) << "tick " << k;
    ASSERT_EQ(fa.actuators, fb.actuators) << "tick " << k;
    ASSERT_EQ(fa.displacement_m, fb.displacement_m) << "tick " << k;
    ASSERT_EQ(fa.pressure_pa, fb.pressure_pa) << "tick " << k;
    ASSERT_EQ(fa.acceleration_g, fb.acceleration_g) << "tick " << k;
    ASSERT_EQ(std::memcmp(&fa.supply_pressure_pa, &fb.supply_pressure_pa, sizeof(double)), 0)
        << "tick " << k;
    ASSERT_EQ(fa.estop_active, fb.estop_active) << "tick " << k;
    ASSERT_EQ(fa.supply_ok, fb.supply_ok) << "tick " << k;
    a.write(command(16, 0.0));
    b.write(command(16, 0.0));
  }
}

TEST(SimBackend, AnIoHangBlocksOneReadOnTheWallClockAndThePlantWaits) {
  config::RigConfig r = rig("sim-bare.yaml");
  config::FaultEvent hang;
  hang.time_s = 0.05;
  hang.kind = config::FaultKind::IoHang;
  hang.duration_s = 0.2;
  r.backend.sim.faults.push_back(hang);
  SimBackend b;
  ASSERT_FALSE(b.configure(r).has_value()) << b.last_error();
  ASSERT_FALSE(b.activate().has_value());
  SensorFrame f;
  double longest = 0;
  int long_reads = 0;
  std::uint64_t tick_after = 0;
  for (int k = 0; k < 200; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(b.read(f), IoStatus::Ok);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s >= 0.2) {
      ++long_reads;
      tick_after = f.tick;
    }
    longest = std::max(longest, s);
    ASSERT_EQ(b.write(command(16, 0.0)), IoStatus::Ok);
  }
  EXPECT_EQ(long_reads, 1) << "the hang fires once";
  EXPECT_GE(longest, 0.2);
  // The fault fires in the step that takes the plant past 50 ms (tick 50 -> 51) and the next
  // read blocks; the plant does not advance while it does (one tick per read/write cycle).
  EXPECT_EQ(tick_after, 51u);
}

TEST(MakeBackend, PicksTheBackendNamedByTheConfig) {
  const auto sim = make_backend(rig("sim.yaml"));
  EXPECT_NE(dynamic_cast<SimBackend*>(sim.get()), nullptr);
  EXPECT_EQ(sim->state(), State::Unconfigured);
}

}  // namespace
}  // namespace shake::hal::sim_backend_test
