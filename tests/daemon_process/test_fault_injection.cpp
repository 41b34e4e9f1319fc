// Fault injection from outside, on the real daemon: each fault kind of the simulated rig fires
// during a campaign's identification (the noise run, the table holding; a stuck valve in the
// excitation run, since a spool stuck while the table holds still changes nothing until it is
// asked to move); the client gets the fault event with its evidence, the campaign replies
// campaign_fault, the run's data up to the fault is kept and readable, status names the fault,
// and once the cause is gone `reset` recovers the rig to armed. test_fault_during_play.cpp does
// the same during a single `play`.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "control/io/signal_file.hpp"
#include "daemon_process.hpp"
#include "injected_fault.hpp"

namespace shake::test::fault_injection_test {
namespace {

using Injected = InjectedFault;

class DaemonFaultInjection : public ::testing::TestWithParam<Injected> {};

TEST_P(DaemonFaultInjection, TripsKeepsTheDataTellsTheClientAndResetRecovers) {
  const Injected& c = GetParam();
  std::string rig = test_rig_text();
  const std::string from = "faults: []";
  const auto at = rig.find(from);
  ASSERT_NE(at, std::string::npos) << "the bare rig's faults list";
  // Over 0.5 s later.
  rig.replace(
      at, from.size(),
      "faults: [{time_s: " + std::to_string(c.time_s) + ", duration_s: 0.5, " + c.fault + "}]");
  DaemonProcess d(rig);
  const std::string ref = d.make_reference(3.0);
  UnixClient client(d.socket()), op(d.socket()), events(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  ASSERT_EQ(request(client, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true) << d.log();
  ASSERT_TRUE(client.send_line(json{
      {"id", 1},
      {"cmd", "campaign"},
      {"reference", ref},
      {"out", (d.dir() / "camp").string()},
      {"identify", true},
      {"iterations", 1}}.dump()));
  const std::string name = expect_fault_event(events, c);
  ASSERT_FALSE(name.empty()) << d.log();

  const auto reply = client.read_line(std::chrono::seconds(60));
  ASSERT_TRUE(reply) << d.log();
  EXPECT_EQ(error_code(json::parse(*reply)), "campaign_fault") << *reply;
  const json summary = json::parse(read_file(d.dir() / "camp" / "summary.json"));
  ASSERT_EQ(summary["interrupted_runs"].size(), 1u) << summary.dump();
  const json& kept = summary["interrupted_runs"][0];
  EXPECT_EQ(kept["outcome"], "fault");
  EXPECT_GT(kept["samples"].get<int>(), 1000);
  EXPECT_EQ(control::read_signal_file((d.dir() / "camp" / kept["file"].get<std::string>()).string(),
                                      "response")
                .samples.rows(),
            kept["samples"].get<int>());

  expect_latched_then_reset_recovers(op, d, name);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

const std::vector<std::string> kFrozenOrImplausible = {"sensor_frozen", "sensor_implausible"};

INSTANTIATE_TEST_SUITE_P(
    EveryKind, DaemonFaultInjection,
    ::testing::Values(
        Injected{"LvdtStuck",
                 "kind: sensor_dropout, actuator: T1_X1, sensor: displacement, mode: stuck",
                 kFrozenOrImplausible, "T1_X1"},
        Injected{"LvdtBias",
                 "kind: sensor_bias, actuator: T1_X1, sensor: displacement, bias: 0.005",
                 {"sensor_implausible"},
                 "T1_X1"},
        Injected{"AccelZero",
                 "kind: sensor_dropout, actuator: T1_Z2, sensor: acceleration, mode: zero",
                 kFrozenOrImplausible, "T1_Z2"},
        Injected{"PressureZero",
                 "kind: sensor_dropout, actuator: T1_X1, sensor: pressure, mode: zero",
                 kFrozenOrImplausible, "T1_X1"},  // the sensor, never its valve
        Injected{"SupplyLoss", "kind: supply_loss, pressure_pa: 12.0e6", {"supply_loss"}, ""},
        Injected{"EStop", "kind: estop", {"estop"}, ""},
        Injected{
            "ValveStuck", "kind: valve_stuck, actuator: T2_Y1", {"valve_stuck"}, "T2_Y1", 30.0}),
    [](const auto& param_info) { return std::string(param_info.param.label); });

}  // namespace
}  // namespace shake::test::fault_injection_test
