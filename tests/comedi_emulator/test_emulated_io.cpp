// ComediBackend on the emulated boards (the real backend code, the real comedilib arithmetic,
// emulated devices): one instruction list per device and direction per tick, every signal's
// scaling and polarity, the calibration chosen, out-of-range readings, the digital lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "comedi_emulator/emulated_board.hpp"
#include "hal/comedi_backend.hpp"
#include "support/no_alloc_guard.hpp"

namespace shake::hal::emulated_io_test {
namespace {

using test::Emu;

constexpr const char* kAo0 = "/dev/comedi0";
constexpr const char* kAo1 = "/dev/comedi1";
constexpr const char* kAi = "/dev/comedi2";
constexpr double kLsb = 20.0 / 65535;  // +-10 V, 16 bits
// A PCI-6733 output once its caldacs hold its calibration: within half a caldac step of its
// offset (0.5 mV) and of its gain (1e-4: 1 mV at 10 V), and one DAC step.
constexpr double kCalibratedV = kLsb + 0.5e-3 + 1e-3;

struct Cycle {
  SensorFrame s;
  CommandFrame c;
};

class EmulatedIo : public ::testing::Test {
 protected:
  void SetUp() override {
    emu.restart(false);
    rig = test::emulated_rig();
  }
  void start() {
    ASSERT_EQ(b.configure(rig), std::nullopt);
    ASSERT_EQ(b.activate(), std::nullopt);
    k.c.actuators = 16;
  }
  void tick() {
    ASSERT_EQ(b.read(k.s), IoStatus::Ok) << b.last_error();
    ASSERT_EQ(b.write(k.c), IoStatus::Ok) << b.last_error();
  }
  Emu emu;
  config::RigConfig rig;
  ComediBackend b;
  Cycle k;
};

TEST_F(EmulatedIo, EachTickIsOneInstructionListPerDeviceAndDirection) {
  start();
  const auto lists = [&](const char* d) { return emu.count(d, 0); };
  const unsigned long ai0 = lists(kAi), ao0 = lists(kAo0), ao1 = lists(kAo1);
  const unsigned long insns0 = emu.count(kAi, 2);
  // configure wrote each PCI-6733 output's caldacs by comedi_data_write (comedilib's
  // comedi_apply_parsed_calibration does so); the tick makes no such call.
  const auto calls = [&] { return emu.count(kAi, 1) + emu.count(kAo0, 1) + emu.count(kAo1, 1); };
  const unsigned long calls0 = calls();
  EXPECT_EQ(calls0, 2u * 16u) << "two caldacs per valve output";
  for (int i = 0; i < 100; ++i) tick();
  // comedi2: its 49 inputs + the DIO word read, then its supply output + DIO word written.
  EXPECT_EQ(lists(kAi) - ai0, 200u);
  EXPECT_EQ(lists(kAo0) - ao0, 100u);
  EXPECT_EQ(lists(kAo1) - ao1, 100u);
  EXPECT_EQ(emu.count(kAi, 2) - insns0, 100u * (49 + 1 + 1 + 1));
  EXPECT_EQ(calls() - calls0, 0u)
      << "no per-channel calls";
  EXPECT_EQ(b.io_stats().ioctls_per_tick, 4u);
  EXPECT_EQ(b.io_stats().ticks, 100u);
  EXPECT_GT(b.io_stats().avg_us, 0.0);
}

TEST_F(EmulatedIo, TheTickAllocatesNothing) {
  start();
  b.set_supply_pressure_target(25e6);
  test::NoAllocGuard guard("500 ComediBackend ticks on the emulated boards");
  for (int i = 0; i < 500; ++i) {
    k.c.valve[3] = 0.001 * (i % 11);
    tick();
  }
  b.deactivate();
}

TEST_F(EmulatedIo, InputsAreScaledThroughTheBoardsCalibration) {
  start();
  // The PCI-6225's converter is off by 0.3 % and 4 mV; its calibration file corrects that.
  emu.set_volts(kAi, 0, 3, 6.0);    // LVDT T1_Z4, 0.0125 m/V
  emu.set_volts(kAi, 0, 16, -2.5);  // pressure T1_Z1, 3 MPa/V
  emu.set_volts(kAi, 0, 47, 9.9);   // accelerometer T2_Y2, 0.5 g/V
  emu.set_volts(kAi, 0, 48, 8.0);   // supply, 3 MPa/V
  tick();
  EXPECT_NEAR(k.s.displacement_m[3], 0.0125 * 6.0, 0.0125 * kLsb);
  EXPECT_NEAR(k.s.pressure_pa[0], 3e6 * -2.5, 3e6 * kLsb);
  EXPECT_NEAR(k.s.acceleration_g[15], 0.5 * 9.9, 0.5 * kLsb);
  EXPECT_NEAR(k.s.supply_pressure_pa, 3e6 * 8.0, 3e6 * kLsb);
  for (const auto& ch : b.channels()) {
    const bool ai_board = ch.device == kAi;
    EXPECT_EQ(ch.cal, ai_board ? CalSource::Softcal : CalSource::Caldacs) << ch.key;
  }
}

TEST_F(EmulatedIo, InvertedPolarityAndOffsetApplyToInputs) {
  rig.backend.comedi.displacement_inputs[5].polarity = -1.0;
  rig.backend.comedi.displacement_inputs[5].offset = 0.002;
  rig.backend.comedi.pressure_inputs[5].polarity = -1.0;
  start();
  emu.set_volts(kAi, 0, 5, 4.0);
  emu.set_volts(kAi, 0, 21, 1.0);
  tick();
  EXPECT_NEAR(k.s.displacement_m[5], -0.0125 * 4.0 + 0.002, 0.0125 * kLsb);
  EXPECT_NEAR(k.s.pressure_pa[5], -3e6, 3e6 * kLsb);
}

TEST_F(EmulatedIo, AReadingAtEitherRailIsNotANumberNotFullScale) {
  start();
  emu.set_volts(kAi, 0, 2, 10.7);  // a saturated LVDT conditioner
  emu.set_volts(kAi, 0, 18, -11.0);
  emu.set_volts(kAi, 0, 1, 9.9);
  tick();
  EXPECT_TRUE(std::isnan(k.s.displacement_m[2]));
  EXPECT_TRUE(std::isnan(k.s.pressure_pa[2]));
  EXPECT_NEAR(k.s.displacement_m[1], 0.0125 * 9.9, 0.0125 * kLsb);
}

TEST_F(EmulatedIo, ValveVoltsFollowScalePolarityAndNull) {
  rig.backend.comedi.valve_outputs[9].polarity = -1.0;
  rig.backend.comedi.valve_outputs[9].null_v = 0.15;
  rig.backend.comedi.valve_outputs[2].null_v = -0.05;
  ASSERT_EQ(b.configure(rig), std::nullopt);
  // Inactive: every valve at its null voltage whatever the frame says.
  k.c.actuators = 16;
  k.c.valve.fill(0.4);
  ASSERT_EQ(b.read(k.s), IoStatus::Ok);
  ASSERT_EQ(b.write(k.c), IoStatus::Ok);
  EXPECT_NEAR(emu.volts(kAo1, 1, 1), 0.15, kCalibratedV);
  EXPECT_NEAR(emu.volts(kAo0, 1, 2), -0.05, kCalibratedV);
  EXPECT_NEAR(emu.volts(kAo0, 1, 0), 0.0, kCalibratedV);
  ASSERT_EQ(b.activate(), std::nullopt);
  k.c.valve.fill(0.0);
  k.c.valve[0] = 0.5;
  k.c.valve[2] = -0.25;
  k.c.valve[9] = 0.3;
  k.c.valve[15] = 1.7;  // beyond full opening: held at +1
  tick();
  EXPECT_NEAR(emu.volts(kAo0, 1, 0), 5.0, kCalibratedV);
  EXPECT_NEAR(emu.volts(kAo0, 1, 2), -0.05 - 2.5, kCalibratedV);
  EXPECT_NEAR(emu.volts(kAo1, 1, 1), 0.15 - 3.0, kCalibratedV);
  EXPECT_NEAR(emu.volts(kAo1, 1, 7), 10.0, kCalibratedV);
}

TEST_F(EmulatedIo, EveryValveReachesBothRailsWithItsSignSoftCalibratedOnesToo) {
  // Valve 15 moves to the PCI-6225's free output, soft-calibrated: its calibration (gain 0.998,
  // -3 mV) puts -10 V at code -56, below the code range. comedi_from_physical's unsigned
  // result wrapped there and came out at +10 V: a full negative command as full positive.
  auto& moved = rig.backend.comedi.valve_outputs[15];
  moved.device = kAi;
  moved.subdevice = 1;
  moved.channel = 1;
  start();
  const auto pin = [&](std::size_t i) {
    const auto& o = rig.backend.comedi.valve_outputs[i];
    return emu.volts(o.device.c_str(), static_cast<unsigned>(o.subdevice),
                     static_cast<unsigned>(o.channel));
  };
  for (const double rail : {-1.0, 1.0, -1.0}) {
    k.c.valve.fill(rail);
    tick();
    for (std::size_t i = 0; i < 16; ++i) {
      EXPECT_NEAR(pin(i), 10.0 * rail, 0.03) << "valve " << i << " commanded " << rail;
    }
  }
  const auto& ch = b.channels();
  const auto soft = std::find_if(ch.begin(), ch.end(), [](const auto& c) {
    return c.device == kAi && c.subdevice == 1 && c.channel == 1;
  });
  ASSERT_NE(soft, ch.end());
  EXPECT_EQ(soft->cal, CalSource::Softcal);
}

TEST_F(EmulatedIo, SupplySetPointGoesThroughTheSoftCalibratedOutput) {
  start();
  b.set_supply_pressure_target(10e6);  // 4e-7 V/Pa
  tick();
  // The PCI-6225's DAC is off by -0.2 % and -3 mV; its calibration corrects the pin.
  EXPECT_NEAR(emu.volts(kAi, 1, 0), 4.0, 1.5 * kLsb);
}

TEST_F(EmulatedIo, HydraulicOutputsFollowTheSetPointOnlyWhileActive) {
  start();
  const auto pump = [&] { return emu.line(kAi, 2, 0); };
  const auto hp = [&] { return emu.line(kAi, 2, 1); };
  tick();
  EXPECT_EQ(pump(), 0);
  b.set_supply_pressure_target(rig.hydraulics.low_pressure_pa);
  tick();
  EXPECT_EQ(pump(), 1);
  EXPECT_EQ(hp(), 0) << "low pressure: the solenoid stays off";
  b.set_supply_pressure_target(rig.hydraulics.supply_pressure_pa);
  tick();
  EXPECT_EQ(hp(), 1);
  ASSERT_EQ(b.deactivate(), std::nullopt);
  EXPECT_EQ(pump(), 0);
  EXPECT_EQ(hp(), 0);
  EXPECT_NEAR(emu.volts(kAi, 1, 0), 0.0, 1.5 * kLsb) << "set-point output at 0 Pa";
}

TEST_F(EmulatedIo, EstopIsActiveLowAndPressureOkActiveHigh) {
  start();
  emu.set_line(kAi, 2, 3, 1);  // chain closed
  emu.set_line(kAi, 2, 4, 1);
  tick();
  EXPECT_FALSE(k.s.estop_active);
  EXPECT_TRUE(k.s.supply_ok);
  emu.set_line(kAi, 2, 3, 0);  // pressed (or the wire cut)
  emu.set_line(kAi, 2, 4, 0);
  tick();
  EXPECT_TRUE(k.s.estop_active);
  EXPECT_FALSE(k.s.supply_ok);
}

TEST_F(EmulatedIo, AStuckInputRepeatsItsSample) {
  start();
  emu.fault("stuck=/dev/comedi2:0:4");
  emu.set_volts(kAi, 0, 4, 1.0);
  tick();
  const double first = k.s.displacement_m[4];
  emu.set_volts(kAi, 0, 4, 3.0);
  emu.set_volts(kAi, 0, 3, 3.0);
  tick();
  EXPECT_EQ(k.s.displacement_m[4], first);
  EXPECT_NEAR(k.s.displacement_m[3], 0.0125 * 3.0, 0.0125 * kLsb);
}

}  // namespace
}  // namespace shake::hal::emulated_io_test
