// The heartbeat line and the external watchdog relay it feeds (watchdog_relay.hpp): every
// tick's write changes the line's level; while it does the relay holds the servo amplifiers
// and the pump; when the ticks stop (a crash, a hang, an SMI stall) for longer than the relay's
// drop-out time it drops them: no valve current, the pump stops and stays off until its enable
// has been off once. The relay keeps wall time, so these tests wait for it (margins of 3x).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "comedi_emulator/emulated_board.hpp"
#include "config/config_text.hpp"
#include "hal/comedi_backend.hpp"

namespace shake::hal::emulated_relay_test {
namespace {

using test::Emu;

constexpr const char* kAi = "/dev/comedi2";
constexpr double kDropMs = 100;

/// The emulated rig with a heartbeat on the PCI-6225's DIO line 2, for the emulator and the
/// backend alike.
std::string rig_with_heartbeat() {
  std::string text = test::emulated_rig_text_elsewhere();
  const std::string anchor = "      pressure_ok: {device: /dev/comedi2, subdevice: 2, channel: 4}";
  const auto at = text.find(anchor);
  EXPECT_NE(at, std::string::npos);
  const auto eol = text.find('\n', at);
  text.insert(eol + 1,
              "      heartbeat: {device: /dev/comedi2, subdevice: 2, channel: 2, relay_drop_ms: " +
                  std::to_string(kDropMs) + "}\n");
  // One file per process: CTest runs this suite's tests side by side, and a file another test
  // is rewriting reads as empty.
  const std::string path =
      ::testing::TempDir() + "comedi-heartbeat-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

void wait_ms(double ms) {
  std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(ms));
}

class EmulatedRelay : public ::testing::Test {
 protected:
  void start(bool plant) {
    path = rig_with_heartbeat();
    setenv("SHAKE_EMU_RIG", path.c_str(), 1);
    setenv("SHAKE_EMU_PLANT", plant ? "1" : "0", 1);
    emu.reset("");
    rig = config::load_rig_config_or_throw(path);
    ASSERT_EQ(b.configure(rig), std::nullopt);
    ASSERT_EQ(b.activate(), std::nullopt);
    c.actuators = 16;
  }
  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(b.read(s), IoStatus::Ok) << b.last_error();
      ASSERT_EQ(b.write(c), IoStatus::Ok) << b.last_error();
    }
  }
  void TearDown() override {
    setenv("SHAKE_EMU_RIG", test::emulated_rig_path().c_str(), 1);
    if (!path.empty()) std::remove(path.c_str());
  }
  Emu emu;
  std::string path;
  config::RigConfig rig;
  ComediBackend b;
  SensorFrame s;
  CommandFrame c;
};

TEST_F(EmulatedRelay, TheTickTogglesTheLineAndTheRelayDropsWhenTheTicksStop) {
  start(false);
  EXPECT_EQ(emu.relay(), 0) << "dropped at power-up: nothing has toggled the line yet";
  int changes = 0;
  int last = emu.line(kAi, 2, 2);
  for (int i = 0; i < 20; ++i) {
    tick();
    const int now = emu.line(kAi, 2, 2);
    changes += now != last ? 1 : 0;
    last = now;
  }
  EXPECT_EQ(changes, 20) << "one change of level per tick";
  EXPECT_EQ(emu.relay(), 1);
  wait_ms(3 * kDropMs);  // the servo loop hangs
  EXPECT_EQ(emu.relay(), 0) << "no toggle for longer than the relay's drop-out time";
  tick(2);
  EXPECT_EQ(emu.relay(), 1) << "the ticks are back";
}

TEST_F(EmulatedRelay, ADroppedRelayStopsThePumpUntilItsEnableCyclesOffAndOn) {
  start(true);
  tick(10);  // the relay energises with the pump's enable off, as at every start
  b.set_supply_pressure_target(rig.hydraulics.supply_pressure_pa);
  tick(3000);  // 3 s of rig time: the pump builds pressure
  const double pressurised = s.supply_pressure_pa;
  ASSERT_GT(pressurised, 0.5 * rig.hydraulics.supply_pressure_pa);
  wait_ms(3 * kDropMs);  // a stall: the relay drops
  ASSERT_EQ(emu.relay(), 0);
  // The ticks come back, and with them the relay: the pump does not, its enable still on.
  tick(3000);
  EXPECT_LT(s.supply_pressure_pa, 0.5 * pressurised) << "the pump stayed off";
  // The enable off once, then on: the contactor closes and the pressure comes back.
  b.set_supply_pressure_target(0.0);
  tick(5);
  b.set_supply_pressure_target(rig.hydraulics.supply_pressure_pa);
  tick(3000);
  EXPECT_GT(s.supply_pressure_pa, 0.5 * rig.hydraulics.supply_pressure_pa);
}

TEST_F(EmulatedRelay, ARelayFasterThanTenTicksIsRefusedNamingTheKey) {
  path = rig_with_heartbeat();
  std::string text = test::read_text(path);
  const auto at = text.find("relay_drop_ms: ");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('}', at) - at, "relay_drop_ms: 4");
  std::ofstream(path) << text;
  setenv("SHAKE_EMU_RIG", path.c_str(), 1);
  setenv("SHAKE_EMU_PLANT", "0", 1);
  emu.reset("");
  const auto loaded = config::load_rig_config_or_throw(path);
  const auto err = b.configure(loaded);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("backend.comedi.digital.heartbeat.relay_drop_ms: 4"), std::string::npos)
      << *err;
  EXPECT_NE(err->find("under 10 servo periods"), std::string::npos) << *err;
}

}  // namespace
}  // namespace shake::hal::emulated_relay_test
