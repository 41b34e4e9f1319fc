// `shakectl commission` on the emulated boards: the checklist's steps run against shaketabled
// and the emulator, and the commissioning record says what each found, with its evidence.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "comedi_emulator/emulated_rig_text.hpp"
#include "daemon_process/daemon_process.hpp"

namespace shake::test::emulated_commission_test {
namespace {

using nlohmann::json;

json read_json(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return json::parse(s.str());
}

const json& step(const json& record, const std::string& name) {
  for (const auto& s : record.at("steps")) {
    if (s.at("step") == name) return s;
  }
  throw std::runtime_error("no step " + name + " in the record");
}

DaemonProcess::Launch emulated(const std::string& faults) {
  DaemonProcess::Launch l;
  l.virtual_time = false;
  l.env = {{"LD_PRELOAD", SHAKE_COMEDI_EMULATOR},
           {"SHAKE_EMU_RIG", emulated_rig_path()},
           {"SHAKE_EMU_FAULTS", faults}};
  return l;
}

/// `shakectl commission` on the rig the daemon runs (its folder), `answers` on its stdin.
ProcessResult commission(const DaemonProcess& d, const std::string& steps,
                         const std::string& answers) {
  return run_process("cd " + d.dir().string() + " && (" + answers + ") | " + SHAKECTL +
                     " commission --config " + d.rig() + " --record record.json --socket " +
                     d.socket() + " --seconds 0.2 --steps " + steps);
}

TEST(EmulatedCommission, ThePreflightTheProbeAndTheLoopbackAreRecordedWithTheirEvidence) {
  const TempDir temp;
  const std::string dir = temp.path().string();
  std::ofstream(dir + "/rig.yaml") << emulated_rig_text_elsewhere();
  // The daemon stopped (nothing on the socket): the probe opens the boards itself.
  const ProcessResult r = run_process(
      "cd " + dir + " && LD_PRELOAD=" + SHAKE_COMEDI_EMULATOR + " SHAKE_EMU_RIG=" +
      emulated_rig_path() + " SHAKE_EMU_PLANT=0 " + SHAKECTL + " commission --config rig.yaml" +
      " --record record.json --socket " + dir + "/none.sock --shaketabled " + SHAKETABLED +
      " --steps preflight,probe,loopback < /dev/null");
  const json rec = read_json(dir + "/record.json");
  EXPECT_EQ(rec.at("format"), "shaketable-commissioning/1");
  EXPECT_EQ(rec.at("rig"), "two 6-DOF tables with a 13 t specimen (emulated Comedi boards)");
  EXPECT_EQ(rec.at("config"), dir + "/rig.yaml");
  ASSERT_EQ(rec.at("steps").size(), 3u) << r.output;
  const json& preflight = step(rec, "preflight");
  // This machine has no PREEMPT_RT kernel: the preflight says so, whatever it concludes.
  EXPECT_NE(preflight.at("evidence").at("output").get<std::string>().find("PREEMPT_RT"),
            std::string::npos)
      << preflight.dump(2);
  EXPECT_EQ(preflight.at("result"),
            preflight.at("evidence").at("exit_code") == 0 ? "pass" : "fail");
  const json& probe = step(rec, "probe");
  EXPECT_EQ(probe.at("result"), "pass") << probe.dump(2);
  const std::string cal = std::string(SHAKE_SOURCE_DIR) + "/config/calibration/emulated-comedi";
  const json& calibration = probe.at("evidence").at("calibration");
  ASSERT_EQ(calibration.size(), 4u) << calibration.dump(2);
  EXPECT_NE(calibration[0].get<std::string>().find("caldacs from " + cal + "0.cal"),
            std::string::npos);
  EXPECT_NE(calibration[2].get<std::string>().find("softcal from " + cal + "2.cal"),
            std::string::npos);
  // Every wired output read back (the emulator carries the rig file's loopback wires).
  const json& loopback = step(rec, "loopback");
  EXPECT_EQ(loopback.at("result"), "pass") << loopback.dump(2);
  const json& pairs = loopback.at("evidence").at("pairs");
  ASSERT_EQ(pairs.size(), 17u) << loopback.dump(2);
  for (const json& p : pairs) EXPECT_EQ(p.at("result"), "pass") << p.dump();
  EXPECT_NE(pairs[16].at("loopback").get<std::string>().find("supply_pressure_output"),
            std::string::npos);
  EXPECT_EQ(r.exit_code, preflight.at("result") == "pass" ? 0 : 1) << r.output;
}

// With the daemon running the probe and the loopback are refused (the daemon holds the boards);
// then every valve at the low stage, one at a time, as `shakectl valve` does it: the emulated
// rig is wired right, so each is "as commanded"; the pressure is off again at the end.
TEST(EmulatedCommission, TheProbeWaitsForTheDaemonAndEveryValvesPolarityIsJudgedAtTheLowStage) {
  DaemonProcess d(emulated_rig_text_elsewhere(), emulated(""));
  const ProcessResult r = commission(d, "probe,loopback,polarity", "true");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const json rec = read_json((d.dir() / "record.json").string());
  EXPECT_EQ(step(rec, "probe").at("result"), "fail");
  EXPECT_NE(step(rec, "probe").at("evidence").at("error").get<std::string>().find(
                "the daemon is running at " + d.socket() + ": stop it first"),
            std::string::npos);
  EXPECT_EQ(step(rec, "loopback").at("result"), "fail");
  EXPECT_NE(step(rec, "loopback").at("evidence").at("error").get<std::string>().find(
                "the daemon is running at " + d.socket() + ": stop it first"),
            std::string::npos);
  const json& polarity = step(rec, "polarity");
  EXPECT_EQ(polarity.at("result"), "pass") << polarity.dump(2);
  const json& valves = polarity.at("evidence").at("valves");
  ASSERT_EQ(valves.size(), 16u);
  EXPECT_EQ(valves[0].at("actuator"), "T1_Z1");
  for (const auto& v : valves) EXPECT_EQ(v.at("polarity"), "as commanded") << v.dump();
  EXPECT_EQ(polarity.at("evidence").at("hydraulics_off").at("hydraulics"), "off");
}

// An e-stop button pressed (the emulator's chain opens at plant tick 500) and released (at
// 3000): estop latched, then cleared by a reset once released.
TEST(EmulatedCommission, APressedEstopLatchesAndAResetClearsItOnceReleased) {
  DaemonProcess d(emulated_rig_text_elsewhere(), emulated("estop_at=500;estop_release_at=3000"));
  const ProcessResult r = commission(d, "estop", "echo y; echo y");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const json rec = read_json((d.dir() / "record.json").string());
  const json& estop = step(rec, "estop");
  EXPECT_EQ(estop.at("result"), "pass") << estop.dump(2);
  EXPECT_EQ(estop.at("evidence").at("status_after_press").at("fault"), "estop");
  EXPECT_EQ(estop.at("evidence").at("reset").at("ok"), true);
}

// The cut-wire test with the emulator's chain: the wire cut at plant tick 500 and reconnected
// at 5000. estop must latch, a reset while it is cut must be refused, and one after reconnecting
// must clear it; the operator's answers to the steps a person does are kept as given.
TEST(EmulatedCommission, TheCutWireLatchesEstopRefusesResetUntilClosedAndAnswersAreKept) {
  DaemonProcess d(emulated_rig_text_elsewhere(), emulated("estop_at=500;estop_release_at=5000"));
  const ProcessResult r =
      commission(d, "cut-wire,heartbeat,sensors,closed-loop",
                 "echo y; echo y; echo 'n T1_X1 LVDT reads negative'; echo s");
  const json rec = read_json((d.dir() / "record.json").string());
  const json& cut = step(rec, "cut-wire");
  EXPECT_EQ(cut.at("result"), "pass") << cut.dump(2);
  EXPECT_EQ(cut.at("evidence").at("status_after_cut").at("fault"), "estop");
  EXPECT_EQ(cut.at("evidence").at("reset_while_open").at("ok"), false);
  EXPECT_EQ(cut.at("evidence").at("reset").at("ok"), true);
  // The emulated rig wires no heartbeat: the step says what that leaves unguarded, and asks
  // nothing (the next answer goes to the sensors).
  const json& heartbeat = step(rec, "heartbeat");
  EXPECT_EQ(heartbeat.at("result"), "fail");
  EXPECT_NE(heartbeat.at("evidence").at("finding").get<std::string>().find("no heartbeat line"),
            std::string::npos);
  const json& sensors = step(rec, "sensors");
  EXPECT_EQ(sensors.at("result"), "fail");
  EXPECT_EQ(sensors.at("evidence").at("operator").at("note"), "T1_X1 LVDT reads negative");
  EXPECT_EQ(sensors.at("evidence").at("signals").size(), 48u);
  ASSERT_EQ(sensors.at("evidence").at("values").size(), 48u) << sensors.dump(2);
  EXPECT_TRUE(sensors.at("evidence").at("values")[0].is_number()) << "T1_Z1's displacement";
  EXPECT_EQ(step(rec, "closed-loop").at("result"), "skipped");
  EXPECT_EQ(r.exit_code, 1) << r.output;
}

}  // namespace
}  // namespace shake::test::emulated_commission_test
