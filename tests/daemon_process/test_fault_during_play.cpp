// Fault injection from outside during a single `play` over the socket, on the real daemon: the
// campaign before it (identification, D0) makes the drive, the fault fires part-way through the
// play that follows (rig time, from the rig's `faults:` list); the client gets the fault event
// naming the actuator, `play` replies run_ended naming its response file, that file holds the
// samples up to the fault and reads as any response file, and `reset` recovers the rig.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "daemon_process.hpp"
#include "injected_fault.hpp"

namespace shake::test::fault_during_play_test {
namespace {

/// Rig time at the end of the campaign below on the bare test rig: hydraulics on, the noise run
/// (10 s), the excitation (120 s) and D0 of the 40 s reference with its fades (measured: 180.6 s
/// in 6 of 6 runs; the idle ticks between requests add next to nothing).
constexpr double kCampaignEndsS = 180.6;
/// The fault fires this long after that, part-way through the play (45 s): the test's requests
/// have 20 s of rig time to start it.
constexpr double kFaultS = kCampaignEndsS + 20.0;

/// The case's time_s is not used: every fault fires at kFaultS.
using DuringPlay = InjectedFault;

class DaemonFaultDuringPlay : public ::testing::TestWithParam<DuringPlay> {};

TEST_P(DaemonFaultDuringPlay, TripsKeepsTheResponseTellsTheClientAndResetRecovers) {
  const DuringPlay& c = GetParam();
  const std::string rig = rig_with(
      test_rig_text(), "faults: []",
      "faults: [{time_s: " + std::to_string(kFaultS) + ", duration_s: 0.5, " + c.fault + "}]");
  DaemonProcess d(rig);
  const std::string ref = d.make_reference(40.0);
  UnixClient client(d.socket()), op(d.socket()), events(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  ASSERT_EQ(request(client, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true) << d.log();
  const json campaign = request(
      client,
      {{"cmd", "campaign"},
       {"reference", ref},
       {"out", (d.dir() / "camp").string()},
       {"identify", true},
       {"iterations", 0}},
      [](const json&) {}, std::chrono::seconds(120));
  ASSERT_EQ(campaign["ok"], true) << campaign.dump() << d.log();
  const double ended_s = request(op, {{"cmd", "status"}})["time_s"].get<double>();

  ASSERT_TRUE(client.send_line(json{{"id", 2}, {"cmd", "play"}}.dump()));
  const double started_s = request(op, {{"cmd", "status"}})["time_s"].get<double>();
  ASSERT_LT(started_s, kFaultS) << "the play started after the fault's time: the campaign ended "
                                   "later than kCampaignEndsS says, or the test was held up";
  std::printf("%s: campaign ended at %.1f s of rig time, the play started by %.1f s\n", c.label,
              ended_s, started_s);
  const std::string name = expect_fault_event(events, c);
  ASSERT_FALSE(name.empty()) << d.log();

  const auto line = client.read_line(std::chrono::seconds(60));
  ASSERT_TRUE(line) << d.log();
  const json reply = json::parse(*line);
  EXPECT_EQ(error_code(reply), "run_ended") << *line;
  const std::string message = error_message(reply);
  EXPECT_NE(message.find("fault"), std::string::npos) << *line;
  // "...; its samples up to the end are in <file>": the play's response up to the fault.
  const std::string marker = "are in ";
  const auto at = message.find(marker);
  ASSERT_NE(at, std::string::npos) << *line;
  const fs::path response = message.substr(at + marker.size());
  EXPECT_NE(response.filename().string().find("_fault"), std::string::npos) << response;
  const std::string csv = read_file(response);
  EXPECT_EQ(csv.rfind("t_s,X1,Y1,Z1,X2,Y2,Z2", 0), 0u) << csv.substr(0, 80);
  const auto rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  const double played_s = static_cast<double>(rows) / 1000.0;
  EXPECT_NEAR(played_s, kFaultS - started_s, 1.0)
      << "the file holds the play up to the fault (" << rows << " samples)";

  expect_latched_then_reset_recovers(op, d, name);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

INSTANTIATE_TEST_SUITE_P(
    SomeKinds, DaemonFaultDuringPlay,
    ::testing::Values(
        DuringPlay{"LvdtBias",
                   "kind: sensor_bias, actuator: T1_X1, sensor: displacement, bias: 0.005",
                   {"sensor_implausible"},
                   "T1_X1"},
        DuringPlay{"ValveStuck", "kind: valve_stuck, actuator: T2_Y1", {"valve_stuck"}, "T2_Y1"},
        DuringPlay{"SupplyLoss", "kind: supply_loss, pressure_pa: 12.0e6", {"supply_loss"}, ""}),
    [](const auto& param_info) { return std::string(param_info.param.label); });

}  // namespace
}  // namespace shake::test::fault_during_play_test
