// shaketabled itself on the emulated boards (tests/emulated-rig.sh's setting: the emulator
// preloaded, the real clock): the batched I/O in `status`, the e-stop line, an I/O failure
// and `reset`, the safe state left on the pins after SIGTERM, and the refusals to start.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "comedi_emulator/emulated_rig_text.hpp"
#include "daemon_process/daemon_process.hpp"

namespace shake::test::emulated_daemon_test {
namespace {

const std::string kRig = test::emulated_rig_path();

std::string rig_text() {
  return test::emulated_rig_text_elsewhere();
}

DaemonProcess::Launch emulated(const std::string& faults, const std::string& dump = "") {
  DaemonProcess::Launch l;
  l.virtual_time = false;
  l.env = {
      {"LD_PRELOAD", SHAKE_COMEDI_EMULATOR}, {"SHAKE_EMU_RIG", kRig}, {"SHAKE_EMU_FAULTS", faults}};
  if (!dump.empty()) l.env.emplace_back("SHAKE_EMU_DUMP", dump);
  return l;
}

json status(UnixClient& c) {
  return request(c, {{"cmd", "status"}});
}

/// Polls `done` every 20 ms for up to 20 s of wall time (the daemon runs on the real clock).
template <class F>
bool wait_until(F done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(EmulatedDaemon, StatusReportsTheBatchedIoOfTheBoards) {
  DaemonProcess d(rig_text(), emulated(""));
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  json s;
  ASSERT_TRUE(wait_until([&] {
    s = status(c);
    return s["loop"]["ticks"].get<std::uint64_t>() > 200;
  })) << d.log();
  EXPECT_EQ(s["loop"]["io"]["ioctls_per_tick"], 4) << s.dump();
  EXPECT_GT(s["loop"]["io"]["io_us"]["avg"].get<double>(), 0.0);
  EXPECT_TRUE(s["fault"].is_null()) << s.dump();
}

TEST(EmulatedDaemon, TheEstopLineLatchesItsFault) {
  DaemonProcess d(rig_text(), emulated("estop_at=300"));
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  json s;
  ASSERT_TRUE(wait_until([&] {
    s = status(c);
    return !s["fault"].is_null();
  })) << d.log();
  EXPECT_EQ(s["fault"], "estop") << s.dump();
}

TEST(EmulatedDaemon, AnIoFailureNamesTheBoardAndResetRecovers) {
  DaemonProcess d(rig_text(), emulated("fail_ioctl=/dev/comedi2@400"));
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  json s;
  ASSERT_TRUE(wait_until([&] {
    s = status(c);
    return !s["fault"].is_null();
  })) << d.log();
  EXPECT_EQ(s["fault"], "io_error") << s.dump();
  const std::string why = s.value("backend_error", "");
  EXPECT_NE(why.find("/dev/comedi2 (ni_pcimio pci-6225): comedi_do_insnlist"), std::string::npos)
      << s.dump();
  EXPECT_NE(why.find("Input/output error"), std::string::npos) << why;
  const json r = request(c, {{"cmd", "reset"}});
  ASSERT_EQ(r["ok"], true) << r.dump() << d.log();
  ASSERT_TRUE(wait_until([&] { return status(c)["fault"].is_null(); })) << status(c).dump();
}

TEST(EmulatedDaemon, ResetRefusesWithTheBoardsMessageWhileItStillFails) {
  DaemonProcess d(rig_text(), emulated("fail_ioctl_sticky=/dev/comedi0@400"));
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  ASSERT_TRUE(wait_until([&] { return !status(c)["fault"].is_null(); })) << d.log();
  const json r = request(c, {{"cmd", "reset"}});
  ASSERT_EQ(r["ok"], false) << r.dump();
  const std::string message = r["error"]["message"];
  EXPECT_NE(message.find("the backend is still failing"), std::string::npos) << message;
  EXPECT_NE(message.find("cannot open /dev/comedi0: Input/output error"), std::string::npos)
      << message;
  EXPECT_EQ(status(c)["fault"], "io_error");
}

TEST(EmulatedDaemon, SigtermAfterHydraulicsOnLeavesValvesAtNullAndThePumpOff) {
  char tmpl[] = "/tmp/shake-emu-dump-XXXXXX";
  const std::string dump = mkdtemp(tmpl);
  DaemonProcess d(rig_text(), emulated("", dump));
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  const json on = request(c, {{"cmd", "hydraulics"}, {"state", "on"}});
  ASSERT_EQ(on["ok"], true) << on.dump() << d.log();
  EXPECT_GT(status(c)["supply_pressure_mpa"].get<double>(), 23.0);
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
  for (const char* board : {"comedi0", "comedi1", "comedi2"}) {
    std::ifstream in(dump + "/" + board + ".pins");
    ASSERT_TRUE(in.good()) << board;
    std::string kind;
    int lines = 0;
    while (in >> kind) {
      ++lines;
      if (kind == "writes") {
        unsigned long n = 0;
        in >> n;
      } else if (kind == "ao") {
        int sub = 0, chan = 0;
        double volts = 0;
        in >> sub >> chan >> volts;
        EXPECT_NEAR(volts, 0.0, 5e-3) << board << " ao " << sub << " " << chan;
      } else {
        int sub = 0;
        unsigned bits = 0;
        in >> sub >> bits;
        EXPECT_EQ(bits & 3u, 0u) << board << ": pump enable and high-pressure solenoid off";
      }
    }
    EXPECT_GT(lines, 0) << board;
  }
  std::filesystem::remove_all(dump);
}

TEST(EmulatedDaemon, AValveWiredTheWrongWayShowsAsInvertedAtTheLowStage) {
  // The boards are wired as the shipped file says; the daemon's copy has T1_X1's valve output
  // inverted, as a servo amplifier with its coil leads swapped would be: closing a loop on it
  // would run away, so this is found with the servo off.
  const std::string from = "channel: 4, range: 0, scale: 10.0}   # T1_X1";
  std::string rig = rig_text();
  const auto at = rig.find(from);
  ASSERT_NE(at, std::string::npos);
  rig.replace(at, from.size(), "channel: 4, range: 0, scale: 10.0, polarity: inverted}   # T1_X1");
  DaemonProcess d(rig, emulated(""));
  auto r = d.ctl("hydraulics low");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  r = d.ctl("--json valve T1_X1 0.02");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  json v = json::parse(r.output);
  EXPECT_EQ(v["polarity"], "inverted") << v.dump();
  EXPECT_EQ(v["moved"], "retracts") << v.dump();
  r = d.ctl("--json valve T1_X2 0.02");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  v = json::parse(r.output);
  EXPECT_EQ(v["polarity"], "as commanded") << "its neighbour, wired right: " << v.dump();
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
}

TEST(EmulatedDaemon, AMissingBoardStopsTheStartNamingDeviceAndKey) {
  const std::string cmd = std::string("SHAKE_BUILD_DIR=") + SHAKE_BINARY_DIR +
                          " SHAKE_EMU_FAULTS='missing=/dev/comedi1' " + SHAKE_SOURCE_DIR +
                          "/tests/emulated-rig.sh --socket /tmp/shake-emu-missing.sock "
                          "--data-dir /tmp/shake-emu-missing";
  const ProcessResult r = run_process(cmd);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("backend.comedi.devices (/dev/comedi1): cannot open /dev/comedi1: No "
                          "such file or directory"),
            std::string::npos)
      << r.output;
  std::filesystem::remove_all("/tmp/shake-emu-missing");
}

TEST(EmulatedDaemon, AWrongBoardIsListedAndTheDaemonRefusesToStart) {
  const std::string cmd = std::string("SHAKE_BUILD_DIR=") + SHAKE_BINARY_DIR +
                          " SHAKE_EMU_FAULTS='board=/dev/comedi2:pci-6229' " + SHAKE_SOURCE_DIR +
                          "/tests/emulated-rig.sh --socket /tmp/shake-emu-board.sock "
                          "--data-dir /tmp/shake-emu-board";
  const ProcessResult r = run_process(cmd);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("board is 'pci-6229', the config expects 'pci-6225'"), std::string::npos)
      << r.output;
  std::filesystem::remove_all("/tmp/shake-emu-board");
}

TEST(EmulatedDaemon, ProbeDescribesTheBoardsReadsEveryInputAndWritesNothing) {
  char tmpl[] = "/tmp/shake-emu-probe-XXXXXX";
  const std::string dump = mkdtemp(tmpl);
  const ProcessResult r =
      run_process(std::string("SHAKE_BUILD_DIR=") + SHAKE_BINARY_DIR + " SHAKE_EMU_DUMP=" + dump +
                  " " + SHAKE_SOURCE_DIR + "/tests/emulated-rig.sh --probe");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string cal = std::string(SHAKE_SOURCE_DIR) + "/config/calibration/emulated-comedi";
  // Which calibration converts each subdevice and channel, and that the probe left the
  // PCI-6733s' caldacs alone.
  for (const std::string& part :
       {std::string("/dev/comedi2: driver ni_pcimio, board pci-6225"),
        "subdevice 0: analog input, 80 channels, soft-calibrated, 65536 steps, ranges 0:[-10, "
        "10] V 1:[-5, 5] V 2:[-1, 1] V 3:[-0.2, 0.2] V, softcal from " + cal + "2.cal\n",
        "subdevice 1: analog output, 8 channels, 65536 steps, ranges 0:[-10, 10] V, caldacs from " +
            cal + "1.cal\n",
        std::string("subdevice 5: calibration, 32 channels, the board's calibration DACs\n"),
        "backend.comedi.displacement_inputs[0] (T1_Z1): /dev/comedi2 subdevice 0 channel 0 "
        "range 0 [-10, 10] V, softcal " + cal + "2.cal: ",
        "backend.comedi.valve_outputs[8] (T2_Z1): /dev/comedi1 subdevice 1 channel 0 range 0 "
        "[-10, 10] V, caldacs " + cal + "1.cal (not written by --probe)\n",
        std::string("backend.comedi.supply_pressure_input: "), std::string("digital: estop"),
        std::string("nothing was written to the boards")}) {
    EXPECT_NE(r.output.find(part), std::string::npos) << part << "\n" << r.output;
  }
  for (const char* board : {"comedi0", "comedi1", "comedi2"}) {
    std::ifstream in(dump + "/" + board + ".pins");
    std::string kind;
    unsigned long writes = 99;
    in >> kind >> writes;
    EXPECT_EQ(kind, "writes") << board;
    EXPECT_EQ(writes, 0u) << board << ": the probe wrote to the board";
  }
  std::filesystem::remove_all(dump);
}

TEST(ComediWithoutBoard, TheExampleRigExitsNamingComedi0AndTheKey) {
  // No emulator: the real libcomedi on a machine without the board. The example names the
  // group `shaketable`, which this machine may not have: without those two lines (at the end
  // of the file, so the line numbers hold), the boards are what stops the start.
  std::ifstream in(std::string(SHAKE_SOURCE_DIR) + "/config/comedi-example.yaml");
  std::string text, line;
  int number = 0, comedi0 = 0;
  while (std::getline(in, line)) {
    ++number;
    if (comedi0 == 0 && line.find("{path: /dev/comedi0") != std::string::npos) comedi0 = number;
    if (line.find("socket_group:") == std::string::npos) {
      text +=
          (line.find("motion_groups:") != std::string::npos ? "  motion_groups: []" : line) + "\n";
    }
  }
  char tmpl[] = "/tmp/shake-no-board-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::ofstream(dir + "/comedi-example.yaml") << text;
  const ProcessResult r =
      run_process(std::string(SHAKETABLED) + " --config " + dir + "/comedi-example.yaml --socket " +
                  dir + "/s.sock --data-dir " + dir + "/data");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("comedi-example.yaml:" + std::to_string(comedi0) +
                          ": backend.comedi.devices (/dev/comedi0): cannot open /dev/comedi0"),
            std::string::npos)
      << r.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shake::test::emulated_daemon_test
