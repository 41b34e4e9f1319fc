// The simulated rig behind the emulated boards is the simulated backend's rig: the same plant,
// seen through the DACs, ADCs and the channel map, reads what SimBackend reads, tick for tick,
// to within what the converters explain; and the e-stop line asserts at its tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "comedi_emulator/emulated_board.hpp"
#include "hal/comedi_backend.hpp"
#include "hal/sim_backend.hpp"

namespace shake::hal::emulated_rig_test {
namespace {

constexpr double kLsbV = 20.0 / 65535;

TEST(EmulatedRig, ReadsWhatTheSimulatedBackendReadsToTheConvertersResolution) {
  test::Emu emu;
  emu.restart(true);
  const config::RigConfig rig = test::emulated_rig();
  config::RigConfig sim_rig = rig;
  sim_rig.backend.kind = config::BackendKind::Sim;
  ComediBackend comedi;
  SimBackend sim;
  ASSERT_EQ(comedi.configure(rig), std::nullopt);
  ASSERT_EQ(sim.configure(sim_rig), std::nullopt);
  // The Comedi backend's configure wrote the valves' null, one plant tick: the same for the
  // simulated backend (a write in Inactive steps its plant, without a sample).
  SensorFrame a, b;
  CommandFrame c;
  c.actuators = 16;
  ASSERT_EQ(sim.write(c), IoStatus::Ok);
  ASSERT_EQ(comedi.activate(), std::nullopt);
  ASSERT_EQ(sim.activate(), std::nullopt);
  // 20 MPa: inside the set-point DAC's range (25 MPa is its full scale).
  comedi.set_supply_pressure_target(20e6);
  sim.set_supply_pressure_target(20e6);
  double worst_x = 0, worst_p = 0, worst_a = 0, moved = 0, x0 = 0;
  for (int k = 0; k < 1500; ++k) {
    ASSERT_EQ(comedi.read(a), IoStatus::Ok) << comedi.last_error();
    ASSERT_EQ(sim.read(b), IoStatus::Ok);
    for (int i = 0; i < 16; ++i) {
      const auto u = static_cast<std::size_t>(i);
      worst_x = std::max(worst_x, std::abs(a.displacement_m[u] - b.displacement_m[u]));
      worst_p = std::max(worst_p, std::abs(a.pressure_pa[u] - b.pressure_pa[u]));
      worst_a = std::max(worst_a, std::abs(a.acceleration_g[u] - b.acceleration_g[u]));
    }
    // The set-point DAC's step and the transducer ADC's step.
    ASSERT_NEAR(a.supply_pressure_pa, b.supply_pressure_pa, 2 * 3e6 * kLsbV) << "tick " << k;
    // Small open-loop valve openings after the pressure is up: the table moves.
    const double u = k > 800 ? 0.01 * std::sin(2 * M_PI * 2.0 * (k - 800) / 1000.0) : 0.0;
    for (int i = 0; i < 16; ++i) c.valve[static_cast<std::size_t>(i)] = i % 4 == 0 ? u : 0.0;
    if (k == 800) x0 = b.displacement_m[0];
    if (k > 800) moved = std::max(moved, std::abs(b.displacement_m[0] - x0));
    ASSERT_EQ(comedi.write(c), IoStatus::Ok);
    ASSERT_EQ(sim.write(c), IoStatus::Ok);
  }
  EXPECT_GT(b.supply_pressure_pa, 15e6) << "the pump ran through the enable line";
  // Not to one converter step: a 16-bit DAC over an even span cannot put out exactly 0 V (half
  // a step off), a PCI-6733 output after its calibration is off by up to half a caldac step
  // (0.5 mV, 1.6 DAC steps: the lab's null_v takes that up on a real rig), and the plant's own
  // sensor quantiser and the board's ADC round on different grids. On trapped oil that offset
  // is a pressure: 0.5 step for 0.5 s is ~35 kPa (bulk modulus x flow x time / chamber
  // volume), 2.1 steps ~150 kPa. The bounds: 0.1 mm against ~1 mm of open-loop motion, 0.8 %
  // of the supply, the accelerometers' noise.
  EXPECT_LT(worst_x, 1e-4);
  EXPECT_LT(worst_p, 0.008 * 25e6);
  EXPECT_LT(worst_a, 2e-3);
  EXPECT_GT(moved, 5e-4) << "the valves moved the table";
  EXPECT_EQ(emu.tick(), 1500);
}

TEST(EmulatedRig, TheEstopLineAssertsAtItsTickAndStopsThePump) {
  test::Emu emu;
  emu.restart(true, "estop_at=50");
  const config::RigConfig rig = test::emulated_rig();
  ComediBackend comedi;
  ASSERT_EQ(comedi.configure(rig), std::nullopt);
  ASSERT_EQ(comedi.activate(), std::nullopt);
  comedi.set_supply_pressure_target(5e6);
  SensorFrame s;
  CommandFrame c;
  c.actuators = 16;
  std::uint64_t pressed_at = 0;
  for (int k = 0; k < 60; ++k) {
    ASSERT_EQ(comedi.read(s), IoStatus::Ok);
    if (s.estop_active && pressed_at == 0) pressed_at = s.tick;
    ASSERT_EQ(comedi.write(c), IoStatus::Ok);
  }
  // The plant is one tick ahead (configure's null write): the read after its 50th step is
  // the backend's tick 49, and the first to see the line.
  EXPECT_EQ(pressed_at, 49u);
}

}  // namespace
}  // namespace shake::hal::emulated_rig_test
