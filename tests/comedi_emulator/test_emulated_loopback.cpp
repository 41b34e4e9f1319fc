// `shaketabled --loopback` on the emulated boards (hal/comedi_loopback.hpp): each output the
// rig file wires back to a spare input is written at test volts and read back through the
// boards' converters and calibration. The emulator carries each loopback's wire (an input pin
// reads its output pin) and can cut one (`loopback_open=K`).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "comedi_emulator/emulated_board.hpp"
#include "config/load.hpp"
#include "hal/comedi_backend.hpp"
#include "hal/comedi_loopback.hpp"

namespace shake::hal::emulated_loopback_test {
namespace {

using test::Emu;

constexpr std::size_t kPairs = 17;  // the emulated rig's 16 valves and the HPU set-point

double worst_error(const LoopbackPair& p) {
  double worst = 0;
  for (const auto& pt : p.points) worst = std::max(worst, std::abs(pt.read_v - pt.written_v));
  return worst;
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

class EmulatedLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
    emu.restart(true);
    rig = test::emulated_rig();
  }
  Emu emu;
  config::RigConfig rig;
};

TEST_F(EmulatedLoopback, EveryWiredOutputReadsBackWithinAMillivoltOrTwoAcrossItsRange) {
  const LoopbackResult r = run_loopback(rig);
  ASSERT_TRUE(r.ok) << r.text;
  ASSERT_EQ(r.pairs.size(), kPairs);
  for (const auto& p : r.pairs) {
    ASSERT_EQ(p.points.size(), 5u) << p.key;
    EXPECT_LT(worst_error(p), 0.003) << p.key << "\n" << r.text;
    // Both rails' neighbourhood: -9 V reads -9 V, not the +10 V of a wrapped code.
    EXPECT_NEAR(p.points.front().written_v, -9.0, 1e-12);
    EXPECT_NEAR(p.points.front().read_v, -9.0, 0.003) << p.key;
    EXPECT_NEAR(p.points.back().read_v, 9.0, 0.003) << p.key;
  }
  expect_has(r.text, "backend.comedi.loopback[0]: backend.comedi.valve_outputs[0] (T1_Z1) -> "
                     "/dev/comedi2 subdevice 0 channel 49");
  expect_has(r.text, "backend.comedi.supply_pressure_output -> /dev/comedi2 subdevice 0 channel 65");
  // Afterwards every output is in its safe state: valves at null, no pressure asked.
  for (const auto& o : rig.backend.comedi.valve_outputs) {
    EXPECT_NEAR(emu.volts(o.device.c_str(), static_cast<unsigned>(o.subdevice),
                          static_cast<unsigned>(o.channel)),
                o.null_v, 0.002);
  }
  EXPECT_NEAR(emu.volts("/dev/comedi2", 1, 0), 0.0, 0.005);
}

TEST_F(EmulatedLoopback, AnUncalibratedBoardFailsItsLoopbacksAndOnlyIts) {
  rig.backend.comedi.devices.at(0).calibration = "none";  // T1's PCI-6733, caldacs at mid-scale
  const LoopbackResult r = run_loopback(rig);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.pairs.size(), kPairs);
  for (std::size_t i = 0; i < kPairs; ++i) {
    const bool t1 = i < 8;
    EXPECT_EQ(r.pairs[i].ok, !t1) << r.pairs[i].key << " (worst " << worst_error(r.pairs[i])
                                  << " V)";
    if (t1) EXPECT_GT(worst_error(r.pairs[i]), 0.02);
  }
  expect_has(r.text, "FAIL");
  expect_has(r.text, "loopback: FAILED");
}

TEST_F(EmulatedLoopback, ACutWireFailsThatLoopbackNamingIt) {
  emu.fault("loopback_open=3");
  const LoopbackResult r = run_loopback(rig);
  EXPECT_FALSE(r.ok);
  for (std::size_t i = 0; i < r.pairs.size(); ++i) EXPECT_EQ(r.pairs[i].ok, i != 3) << i;
  EXPECT_NEAR(r.pairs.at(3).points.front().read_v, 0.0, 0.003);  // the floating input
  expect_has(r.text, "backend.comedi.loopback[3]: backend.comedi.valve_outputs[3] (T1_Z4)");
}

TEST_F(EmulatedLoopback, PressureOnTheSupplyRefusesItWithNothingWritten) {
  emu.restart(false);  // the test drives the pins: the supply transducer reads 15 MPa
  const auto& s = rig.backend.comedi.supply_pressure_input;
  emu.set_volts(s.device.c_str(), static_cast<unsigned>(s.subdevice),
                static_cast<unsigned>(s.channel), 5.0);
  const LoopbackResult r = run_loopback(rig);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.pairs.empty());
  expect_has(r.text, "loopback refused, nothing written: the supply reads 15 MPa");
  expect_has(r.text, "stop the pump first");
  for (const auto& o : rig.backend.comedi.valve_outputs) {
    EXPECT_NEAR(emu.volts(o.device.c_str(), static_cast<unsigned>(o.subdevice),
                          static_cast<unsigned>(o.channel)),
                o.null_v, 0.002);
  }
}

TEST_F(EmulatedLoopback, ALoopbackInputOnAMappedChannelIsAFrontEndProblemOfEveryStart) {
  // The front end's check covers the loopbacks too: a daemon would refuse this map as well.
  rig.backend.comedi.loopback.at(2).input.channel = 5;  // T1_X2's LVDT
  ComediBackend b;
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "backend.comedi.loopback[2].input");
  const LoopbackResult r = run_loopback(rig);
  EXPECT_FALSE(r.ok);
  expect_has(r.text, "backend.comedi.loopback[2].input");
}

TEST_F(EmulatedLoopback, NoLoopbackConfiguredIsSaidWithTheKeyToAdd) {
  rig.backend.comedi.loopback.clear();
  const LoopbackResult r = run_loopback(rig);
  EXPECT_FALSE(r.ok);
  expect_has(r.text, "backend.comedi.loopback is empty");
}

TEST(LoopbackConfig, AnOutputThatIsNoActuatorNorTheSupplyIsNamedWithItsLine) {
  std::string text = test::emulated_rig_text_elsewhere();
  const std::string good = "output: T1_Z4,";
  const auto at = text.find(good);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, good.size(), "output: T1_Z7,");
  const std::string path =
      ::testing::TempDir() + "loopback-bad-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  const auto loaded = config::load_rig_config(path);
  std::remove(path.c_str());
  ASSERT_FALSE(loaded.ok());
  const std::string e = loaded.errors.front().str();
  expect_has(e, path + ":186:");  // the entry's line in the shipped file
  expect_has(e, "backend.comedi.loopback[3].output");
  expect_has(e, "'T1_Z7' is neither an actuator (its valve output) nor supply_pressure");
  expect_has(e, "did you mean 'T1_Z");
}

TEST(LoopbackConfig, TheTestVoltsSpanWhatBothRangesShareWithTheSafeStateInTheMiddle) {
  const auto v = loopback_test_volts(-10.0, 10.0, 0.0);
  EXPECT_EQ(v, (std::vector<double>{-9.0, -4.5, 0.0, 4.5, 9.0}));
  const auto u = loopback_test_volts(0.0, 5.0, -1.0);  // a unipolar input: null clamped in
  EXPECT_DOUBLE_EQ(u[2], 0.0);
  EXPECT_DOUBLE_EQ(u.back(), 4.75);
}

}  // namespace
}  // namespace shake::hal::emulated_loopback_test
