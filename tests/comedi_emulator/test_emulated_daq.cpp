// `pacing: daq` on the emulated boards: the hardware-timed scan the backend sends (period,
// channel list, aref, ranges), the board's scan clock pacing the loop (N ticks = N scans), a
// buffer overrun and a stalled scan clock as named faults with the valves at null, recovery by
// reconfiguring, the board's refusal of a period named, and no allocation in the tick.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>
#include <vector>

#include "comedi_emulator/emulated_board.hpp"
#include "config/config_text.hpp"
#include "daemon/rt/clock.hpp"
#include "daemon/rt/periodic_loop.hpp"
#include "hal/comedi_backend.hpp"
#include "hal/comedi_scan.hpp"
#include "support/no_alloc_guard.hpp"

namespace shake::hal::emulated_daq_test {
namespace {

using test::Emu;

constexpr const char* kAo0 = "/dev/comedi0";
constexpr const char* kAi = "/dev/comedi2";
constexpr int kInputs = 49;  // 16 LVDTs, 16 pressures, 16 accelerometers, the supply

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

class EmulatedDaq : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("SHAKE_EMU_SCAN_CLOCK");
    rig = test::emulated_rig();
    rig.backend.comedi.pacing = config::ComediPacing::Daq;
    k.c.actuators = 16;
  }
  void TearDown() override { unsetenv("SHAKE_EMU_SCAN_CLOCK"); }
  void start(bool plant, const char* faults = "") {
    emu.restart(plant, faults);
    ASSERT_EQ(b.configure(rig), std::nullopt);
    ASSERT_EQ(b.activate(), std::nullopt);
  }
  void tick() {
    ASSERT_EQ(b.read(k.s), IoStatus::Ok) << b.last_error();
    ASSERT_EQ(b.write(k.c), IoStatus::Ok) << b.last_error();
  }
  /// Ticks until the backend fails; the number of good ticks.
  int ticks_until_failure(int limit) {
    for (int i = 0; i < limit; ++i) {
      if (b.read(k.s) != IoStatus::Ok) return i;
      b.write(k.c);
    }
    return -1;
  }
  /// The backend decides nothing on an error: the station's null write, which the output
  /// boards (still answering) carry out while Error is reported.
  void null_as_the_station_does() {
    k.c.valve.fill(0.0);
    EXPECT_EQ(b.write(k.c), IoStatus::Error);
    expect_valves_at_null();
  }
  void expect_valves_at_null() {
    for (unsigned ch = 0; ch < 8; ++ch) {
      EXPECT_NEAR(emu.volts(kAo0, 1, ch), rig.backend.comedi.valve_outputs[ch].null_v, 1e-3)
          << "T1 valve " << ch;
    }
  }
  Emu emu;
  config::RigConfig rig;
  ComediBackend b;
  struct {
    SensorFrame s;
    CommandFrame c;
  } k;
};

/// The tests whose board scans on the wall clock (SHAKE_EMU_SCAN_CLOCK=wall): CTest runs them
/// alone, as the other real-clock tests (label realclock), so a busy machine cannot starve the
/// emulated board's clock thread past the 2-period watchdog.
class EmulatedDaqRealClock : public EmulatedDaq {};

TEST_F(EmulatedDaq, TheCommandScansEveryMappedInputAtTheLoopPeriod) {
  // Differential on AI 70, paired with AI 78 (ni_pcimio: n with n+8 in each bank of 16),
  // which no other input uses; on its own channel 20 the pair would take T2_X1's 28.
  rig.backend.comedi.pressure_inputs[4].channel = 70;
  rig.backend.comedi.pressure_inputs[4].aref = config::ComediAref::Differential;
  rig.backend.comedi.acceleration_inputs[2].range = 1;  // +-5 V
  start(false);
  comedi_cmd cmd{};
  std::vector<unsigned> list(256);
  ASSERT_EQ(emu.command(kAi, &cmd, list.data(), 256), kInputs);
  EXPECT_EQ(cmd.subdev, 0u);
  EXPECT_EQ(cmd.start_src, static_cast<unsigned>(TRIG_NOW));
  EXPECT_EQ(cmd.scan_begin_src, static_cast<unsigned>(TRIG_TIMER));
  EXPECT_EQ(cmd.scan_begin_arg, 1'000'000u) << "one scan per 1 kHz period";
  EXPECT_EQ(cmd.convert_src, static_cast<unsigned>(TRIG_TIMER));
  EXPECT_EQ(cmd.convert_arg, 4000u) << "the PCI-6225's fastest conversion";
  EXPECT_EQ(cmd.scan_end_src, static_cast<unsigned>(TRIG_COUNT));
  EXPECT_EQ(cmd.scan_end_arg, static_cast<unsigned>(kInputs));
  EXPECT_EQ(cmd.stop_src, static_cast<unsigned>(TRIG_NONE));
  EXPECT_NE(cmd.flags & CMDF_WAKE_EOS, 0u) << "the reader wakes at each end of scan";
  // The list in the map's order: displacements, pressures, accelerations, the supply.
  const auto& m = rig.backend.comedi;
  std::vector<const config::ComediChannel*> order;
  for (const auto* l : {&m.displacement_inputs, &m.pressure_inputs, &m.acceleration_inputs}) {
    for (const auto& c : *l) order.push_back(&c);
  }
  order.push_back(&m.supply_pressure_input);
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(CR_CHAN(list[i]), static_cast<unsigned>(order[i]->channel)) << i;
    EXPECT_EQ(CR_RANGE(list[i]), static_cast<unsigned>(order[i]->range)) << i;
  }
  EXPECT_EQ(CR_AREF(list[16 + 4]), static_cast<unsigned>(AREF_DIFF));
  EXPECT_EQ(CR_AREF(list[16]), static_cast<unsigned>(AREF_GROUND));
  EXPECT_EQ(CR_RANGE(list[32 + 2]), 1u);
  ASSERT_NE(b.scan(), nullptr);
  EXPECT_TRUE(b.paces());
}

TEST_F(EmulatedDaqRealClock,
       ActivatingStartsAFreshAcquisitionSoTheScansOfInactiveTimeAreNoBacklog) {
  setenv("SHAKE_EMU_SCAN_CLOCK", "wall", 1);
  // At 250 Hz the board's watchdog (2 periods) allows 8 ms for the emulator's first scan after
  // activate: at 1 kHz, 2 ms, which a loaded 2-core machine's scheduler does not always give
  // the emulator's scan thread (seen with a sanitizer build beside the suite).
  rig.fs_hz = 250;
  emu.restart(false);
  ASSERT_EQ(b.configure(rig), std::nullopt);
  // Configured and unread for 3.2 s: 800 scans, more than the 64 KiB buffer holds (668).
  std::this_thread::sleep_for(std::chrono::milliseconds(3200));
  ASSERT_EQ(b.activate(), std::nullopt) << b.last_error();
  const PeriodWait w = b.wait_next_period();
  EXPECT_TRUE(w.paced) << b.last_error();
  EXPECT_LT(w.skipped, 20u) << "the scans made while Inactive were dropped with that command";
  tick();
}

TEST_F(EmulatedDaq, EachTickTakesOneScanAndTheInputsComeFromIt) {
  start(false);
  const unsigned long scans0 = emu.count(kAi, 4), insns0 = emu.count(kAi, 2);
  for (int i = 0; i < 200; ++i) {
    emu.set_volts(kAi, 0, 3, 0.01 * (i % 50));  // LVDT T1_Z4, 0.0125 m/V
    tick();
    EXPECT_NEAR(k.s.displacement_m[3], 0.0125 * 0.01 * (i % 50), 0.0125 * 2 * 20.0 / 65535);
  }
  EXPECT_EQ(emu.count(kAi, 4) - scans0, 200u) << "200 ticks, 200 scans";
  // comedi2's instructions per tick: the DIO word read, the supply output and DIO word
  // written; no analogue input is read by an instruction any more.
  EXPECT_EQ(emu.count(kAi, 2) - insns0, 200u * 3);
  // ppoll + read of the scan, the DIO list, three output lists.
  EXPECT_EQ(b.io_stats().ioctls_per_tick, 6u);
}

TEST_F(EmulatedDaqRealClock, TheBoardsScanClockPacesTheLoopInPlaceOfTheCpuClock) {
  // The board's oscillator runs twice as fast as the loop's period says (a 4 ms loop, scans
  // every 2 ms, on the real clock). Paced by the board, every scan is a tick or a missed period
  // the loop counts; a loop on the CPU's 4 ms clock would take 100 ticks while 200 scans went
  // by, half of them dropped without a word.
  setenv("SHAKE_EMU_SCAN_CLOCK", "wall:0.5", 1);
  rig.fs_hz = 250;
  start(true);
  struct Pacer final : daemon::rt::Pacer {
    Backend* b = nullptr;
    daemon::rt::Pace wait_next_period() noexcept override {
      const PeriodWait w = b->wait_next_period();
      return {w.paced, w.waited, w.skipped};
    }
  } pacer;
  pacer.b = &b;
  struct Tick {
    Backend* b;
    SensorFrame* s;
    CommandFrame* c;
    int failures = 0;
    void operator()(const daemon::rt::TickInfo&) noexcept {
      if (b->read(*s) != IoStatus::Ok || b->write(*c) != IoStatus::Ok) ++failures;
    }
  } body{&b, &k.s, &k.c};
  daemon::rt::RealClock clock;
  auto stats = std::make_unique<daemon::rt::LatencyStats>();
  daemon::rt::PeriodicLoop<Tick> loop(clock, {4'000'000, 1'000'000}, body, *stats, nullptr, &pacer);
  // Scans made before the loop started are in the buffer: the first wait skips them.
  const unsigned long scans0 = emu.count(kAi, 4);
  loop.run(100);
  const unsigned long scans = emu.count(kAi, 4) - scans0;
  ASSERT_EQ(body.failures, 0) << b.last_error();
  const auto s = stats->snapshot();
  EXPECT_EQ(s.ticks, 100u);
  // The last scan may have been made after the last tick took its own.
  EXPECT_GE(scans + 1, 100u + s.missed);
  EXPECT_LE(scans, 100u + s.missed + 1u) << "every scan was a tick or a counted miss";
}

TEST_F(EmulatedDaq, ABufferOverrunIsAFaultNamingTheDeviceWithTheValvesAtNull) {
  start(true, "scan_overrun_at=/dev/comedi2@40");
  k.c.valve.fill(0.02);
  EXPECT_EQ(ticks_until_failure(100), 40);
  EXPECT_EQ(b.state(), State::Error);
  const std::string err = b.last_error();
  expect_has(err, "/dev/comedi2 (pacing: daq, subdevice 0, 49 channels every 1000000 ns)");
  expect_has(err, "buffer overflow, scans lost (read: Broken pipe)");
  expect_has(err, "backend.comedi.pacing");
  null_as_the_station_does();
  // Reconfiguring (what `reset` does) starts a new acquisition.
  const unsigned long commands = emu.count(kAi, 5);
  ASSERT_EQ(b.configure(rig), std::nullopt) << b.last_error();
  ASSERT_EQ(b.activate(), std::nullopt);
  for (int i = 0; i < 50; ++i) tick();
  EXPECT_GT(emu.count(kAi, 5), commands) << "a new command after the reset";
}

TEST_F(EmulatedDaq, AStalledScanClockIsTheWatchdogWithinTwoPeriods) {
  start(true, "scan_stall_at=/dev/comedi2@30");
  k.c.valve.fill(0.02);
  for (int i = 0; i < 30; ++i) tick();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(b.read(k.s), IoStatus::Error);
  const double waited_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited_ms, 1.0) << "it waited for the scan before giving up";
  EXPECT_LT(waited_ms, 100.0) << "and did not hang (the deadline is 2 periods)";
  EXPECT_EQ(b.state(), State::Error);
  expect_has(b.last_error(), "/dev/comedi2 (pacing: daq");
  expect_has(b.last_error(), "no scan within 2 periods (the board's scan clock stopped)");
  null_as_the_station_does();
  ASSERT_EQ(b.configure(rig), std::nullopt) << b.last_error();
  ASSERT_EQ(b.activate(), std::nullopt);
  for (int i = 0; i < 50; ++i) tick();
}

TEST_F(EmulatedDaq, APeriodTheBoardCannotScanIsRefusedNamingWhatItChanged) {
  rig.fs_hz = 10000;  // 100 us: 49 conversions of 4 us do not fit
  emu.restart(false);
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "backend.comedi.pacing: /dev/comedi2 subdevice 0: pacing: daq:");
  expect_has(*err, "scan_begin_arg 100000 -> 196000 ns");
  EXPECT_EQ(b.state(), State::Unconfigured);
  EXPECT_EQ(emu.count(kAi, 5), 0u) << "no acquisition was started";
}

// backend.comedi.convert_interval_ns: settling time between the conversions of a scan. An
// interval the board's timer takes goes into the command; one it would round, or one whose
// 49 conversions overrun the period (ni_ai_cmdtest step 4 raises scan_begin_arg), is refused
// naming what the board offers.
TEST_F(EmulatedDaq, TheConversionIntervalIsTheConfigsOrARefusalNamingTheBoardsOwn) {
  rig.backend.comedi.convert_interval_ns = 10000;
  start(false);
  comedi_cmd cmd{};
  std::vector<unsigned> list(256);
  ASSERT_EQ(emu.command(kAi, &cmd, list.data(), 256), kInputs);
  EXPECT_EQ(cmd.convert_arg, 10000u);
  EXPECT_EQ(cmd.scan_begin_arg, 1'000'000u);

  ASSERT_EQ(b.deactivate(), std::nullopt);
  const unsigned long commands = emu.count(kAi, 5);
  rig.backend.comedi.convert_interval_ns = 10020;  // the 6225's timer steps 50 ns
  auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err,
             "backend.comedi.convert_interval_ns 10020: the board converts 10000 ns apart "
             "instead");
  rig.backend.comedi.convert_interval_ns = 30000;  // 49 x 30 us > 1 ms
  err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "scan_begin_arg 1000000 -> 1470000 ns");
  EXPECT_EQ(emu.count(kAi, 5), commands) << "no acquisition was started";
}

// comedi_fops.c: read() on the file takes its read subdevice's buffer, and only a subdevice
// that takes input commands (SDF_CMD_READ) can be it; the backend sets it to the scanned one
// before the command, as demo/cmd.c does (the scans above arrive through it).
TEST_F(EmulatedDaq, OnlyASubdeviceThatTakesInputCommandsCanBeTheReadSubdevice) {
  emu.restart(false);
  comedi_t* h = comedi_open(kAi);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(comedi_get_read_subdevice(h), 0) << "ni_pcimio's default: the analogue inputs";
  EXPECT_EQ(comedi_set_read_subdevice(h, 2), -1) << "the DIO subdevice takes no input command";
  EXPECT_EQ(comedi_errno(), EINVAL);
  EXPECT_EQ(comedi_set_read_subdevice(h, 9), -1) << "no such subdevice";
  EXPECT_EQ(comedi_set_read_subdevice(h, 0), 0);
  EXPECT_EQ(comedi_get_read_subdevice(h), 0);
  comedi_close(h);
}

// Advantech's PCI-1710 (adv_pci1710.c, pci171x_ai_cmdtest) starts no scan by a timer: its
// scans follow one another (scan_begin TRIG_FOLLOW), the channels converted across the whole
// period. The scan is refused naming that, not turned silently into one that skews the inputs.
TEST_F(EmulatedDaq, ABoardWhoseScansOnlyFollowOneAnotherIsRefusedNamingWhy) {
  std::string text = test::emulated_rig_text_elsewhere();
  const std::string entry = "      - {path: /dev/comedi2, driver: ni_pcimio, board: pci-6225,";
  const auto at = text.find(entry);
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "      - {path: /dev/comedi3, driver: adv_pci1710, board: pci1710}\n");
  const std::string path =
      ::testing::TempDir() + "rig-with-pci1710-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  setenv("SHAKE_EMU_RIG", path.c_str(), 1);
  setenv("SHAKE_EMU_PLANT", "0", 1);
  emu.reset("");
  comedi_t* h = comedi_open("/dev/comedi3");
  ASSERT_NE(h, nullptr);
  EXPECT_STREQ(comedi_get_driver_name(h), "adv_pci1710");
  comedi_cmd mask{};
  ASSERT_EQ(comedi_get_cmd_src_mask(h, 0, &mask), 0);
  EXPECT_EQ(mask.scan_begin_src, static_cast<unsigned>(TRIG_FOLLOW));
  EXPECT_EQ(mask.convert_src, static_cast<unsigned>(TRIG_TIMER | TRIG_EXT));
  std::vector<unsigned> chanspecs;
  for (unsigned c = 0; c < 8; ++c) chanspecs.push_back(CR_PACK(c, 4, AREF_GROUND));
  ComediScan scan;
  const auto err = scan.setup(h, "/dev/comedi3", 0, chanspecs, 1'000'000);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "/dev/comedi3 subdevice 0: pacing: daq: this board starts no scan by a timer "
                   "(its command offers scan_begin TRIG_FOLLOW only)");
  expect_has(*err, "use pacing: software with it");
  EXPECT_EQ(emu.count("/dev/comedi3", 5), 0u) << "no acquisition was started";
  // The board's own command, as its driver takes it: scans back to back, 125 us per
  // conversion (its 8254 on a 10 MHz base steps 100 ns: step 4 rounds to it).
  comedi_cmd own{};
  own.subdev = 0;
  own.start_src = TRIG_NOW;
  own.scan_begin_src = TRIG_FOLLOW;
  own.convert_src = TRIG_TIMER;
  own.convert_arg = 125'030;
  own.scan_end_src = TRIG_COUNT;
  own.scan_end_arg = 8;
  own.stop_src = TRIG_NONE;
  own.chanlist = chanspecs.data();
  own.chanlist_len = 8;
  EXPECT_EQ(comedi_command_test(h, &own), 4);
  EXPECT_EQ(own.convert_arg, 125'000u);
  EXPECT_EQ(comedi_command_test(h, &own), 0);
  comedi_close(h);
  setenv("SHAKE_EMU_RIG", test::emulated_rig_path().c_str(), 1);
}

TEST_F(EmulatedDaq, ThePacedTickAllocatesNothing) {
  start(true);
  b.set_supply_pressure_target(25e6);
  test::NoAllocGuard guard("500 DAQ-paced ComediBackend ticks (wait, read, write)");
  for (int i = 0; i < 500; ++i) {
    k.c.valve[3] = 0.001 * (i % 11);
    const PeriodWait w = b.wait_next_period();
    if (!w.paced) break;
    tick();
  }
  b.deactivate();
}

}  // namespace
}  // namespace shake::hal::emulated_daq_test
