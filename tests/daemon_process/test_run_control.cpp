// Ending a job from the socket (stop), and a fault latched by the servo thread during a
// campaign: the fault event, the fault state and its guard, a reset that cannot clear it.
#include <gtest/gtest.h>

#include <algorithm>

#include "control/io/signal_file.hpp"
#include "daemon_process.hpp"

namespace shake::test::run_control_test {
namespace {

json start_campaign(UnixClient& c, const DaemonProcess& d, const std::string& ref, int iterations) {
  const json r = request(c, {{"cmd", "hydraulics"}, {"state", "on"}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  c.send_line(json{{"id", "camp"},
                   {"cmd", "campaign"},
                   {"reference", ref},
                   {"identify", true},
                   {"method", "adaptive"},
                   {"iterations", iterations},
                   {"out", (d.dir() / "camp").string()}}
                  .dump());
  return r;
}

TEST(DaemonRunControl, StopEndsTheCampaignAfterARampDownAndTheTableHolds) {
  DaemonProcess d;
  const std::string ref = d.make_reference(4.0);
  UnixClient c(d.socket());
  UnixClient op(d.socket());
  UnixClient events(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  start_campaign(c, d, ref, 4);
  ASSERT_TRUE(wait_event(events, [](const json& e) {
    return e["event"] == "progress" && e["stage"] == "iter_0" && e["fraction"] > 0.3;
  }));
  const json stop = request(op, {{"cmd", "stop"}});
  EXPECT_EQ(stop["ok"], true) << stop.dump();
  EXPECT_EQ(stop["stopping"], "campaign");
  const auto line = c.read_line(std::chrono::seconds(30));
  ASSERT_TRUE(line);
  const json r = json::parse(*line);
  EXPECT_EQ(r["id"], "camp");
  EXPECT_EQ(error_code(r), "campaign_aborted") << r.dump();
  EXPECT_EQ(r["result"], "aborted");
  const json s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "armed") << "stopped, not aborted: the servo holds";
  EXPECT_EQ(s["servo_mode"], "hold");
  EXPECT_EQ(json::parse(read_file(d.dir() / "camp" / "summary.json"))["result"], "aborted");
  EXPECT_FALSE(fs::exists(d.dir() / "camp" / "iter_1.h5")) << "no run after the stop";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonRunControl, IdentifyThenIterateTheLoadedReferenceThenPlayTheDrive) {
  DaemonProcess d;
  const std::string ref = d.make_reference(3.0);
  UnixClient c(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const std::string saved = (d.dir() / "id_frf.csv").string();
  const json id = request(c, {{"cmd", "identify"}, {"save_frf", saved}});
  ASSERT_EQ(id["ok"], true) << id.dump();
  EXPECT_GT(id["lines"].get<int>(), 100);
  EXPECT_TRUE(fs::exists(saved));
  json s = request(c, {{"cmd", "status"}});
  EXPECT_EQ(s["frf"]["source"], "identified");
  EXPECT_EQ(request(c, {{"cmd", "load-reference"}, {"path", ref}})["ok"], true);
  const json it = request(c, {{"cmd", "iterate"}, {"iterations", 1}, {"method", "traditional"}});
  ASSERT_EQ(it["ok"], true) << it.dump();
  const fs::path out = it["out"].get<std::string>();
  EXPECT_EQ(out.parent_path(), d.dir() / "data") << "iterate writes into the data folder";
  const json summary = json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["frf"]["source"], "file");
  EXPECT_EQ(summary["iterations"].size(), 2u);
  EXPECT_EQ(summary["method"], "traditional");

  // The last control drive is the current one; play runs it once and records the response.
  s = request(c, {{"cmd", "status"}});
  EXPECT_EQ(s["drive"]["source"], (out / "iter_1.h5").string());
  // Limits tightened after the drive was made: play refuses it and moves nothing.
  const json old_limit =
      request(c, {{"cmd", "set"}, {"path", "limits.displacement_m.x"}, {"value", 1e-4}});
  ASSERT_EQ(old_limit["ok"], true) << old_limit.dump();
  const auto tick_before = request(c, {{"cmd", "status"}})["run"];
  const json refused = request(c, {{"cmd", "play"}});
  EXPECT_EQ(error_code(refused), "limits_exceeded") << refused.dump();
  EXPECT_NE(error_message(refused).find("X1 displacement"), std::string::npos) << refused.dump();
  EXPECT_NE(error_message(refused).find("iter_1.h5"), std::string::npos);
  EXPECT_EQ(request(c, {{"cmd", "status"}})["run"], tick_before) << "no run was started";
  ASSERT_EQ(request(c, {{"cmd", "set"},
                        {"path", "limits.displacement_m.x"},
                        {"value", old_limit["old"]}})["ok"],
            true);
  const json play = request(c, {{"cmd", "play"}});
  ASSERT_EQ(play["ok"], true) << play.dump();
  EXPECT_TRUE(fs::exists(play["response"].get<std::string>()));
  EXPECT_EQ(play["samples"], summary["reference"]["samples"]);
  // save-frf writes the current FRF where asked.
  const std::string again = (d.dir() / "again.csv").string();
  EXPECT_EQ(request(c, {{"cmd", "save-frf"}, {"path", again}})["ok"], true);
  EXPECT_TRUE(fs::exists(again));
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonRunControl, AFaultLatchesAndResetSaysWhenItsCauseRemains) {
  // A displacement transducer drops out (NaN) 3 s of rig time into the campaign.
  std::string rig = test_rig_text();
  const std::string from = "faults: []";
  const auto at = rig.find(from);
  ASSERT_NE(at, std::string::npos) << "the bare rig's faults list";
  rig.replace(at, from.size(),
              "faults: [{time_s: 9, kind: sensor_dropout, actuator: T1_X1, sensor: displacement, "
              "mode: nan}]");
  DaemonProcess d(rig);
  const std::string ref = d.make_reference(3.0);
  UnixClient c(d.socket());
  UnixClient op(d.socket());
  UnixClient events(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  start_campaign(c, d, ref, 2);
  json fault;
  ASSERT_TRUE(wait_event(events, [&](const json& e) {
    fault = e;
    return e["event"] == "fault";
  })) << d.log();
  EXPECT_EQ(fault["fault"], "sensor_invalid") << fault.dump();
  const auto line = c.read_line(std::chrono::seconds(30));
  ASSERT_TRUE(line);
  EXPECT_EQ(error_code(json::parse(*line)), "campaign_fault") << *line;
  // The run the fault ended (the identification's noise run) is kept up to the fault, marked
  // as faulted, and readable as any response file.
  const json summary = json::parse(read_file(d.dir() / "camp" / "summary.json"));
  ASSERT_EQ(summary["interrupted_runs"].size(), 1u) << summary.dump();
  const json& kept = summary["interrupted_runs"][0];
  EXPECT_EQ(kept["name"], "noise");
  EXPECT_EQ(kept["outcome"], "fault");
  EXPECT_GT(kept["samples"].get<int>(), 1000) << "3.5 s of rig time ran before the fault";
  EXPECT_EQ(kept["file"], "noise_fault.h5");
  const control::Signals response = control::read_signal_file(
      (d.dir() / "camp" / kept["file"].get<std::string>()).string(), "response");
  EXPECT_EQ(response.channels, (std::vector<std::string>{"X1", "Y1", "Z1", "X2", "Y2", "Z2"}));
  EXPECT_EQ(response.samples.rows(), kept["samples"].get<int>());
  json s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "fault");
  EXPECT_EQ(s["fault"], "sensor_invalid");
  const json play = request(op, {{"cmd", "play"}});
  EXPECT_EQ(error_code(play), "wrong_state");
  EXPECT_NE(error_message(play).find("fault"), std::string::npos) << play.dump();
  EXPECT_EQ(error_code(request(op, {{"cmd", "set"}, {"path", "servo.gains.x.kp"}, {"value", 1}})),
            "wrong_state");
  // The transducer stays dead (NaN): reset puts valves at null and the pressure off, but the
  // fault latches again and says so.
  const json reset = request(op, {{"cmd", "reset"}});
  EXPECT_EQ(error_code(reset), "reset_failed") << reset.dump();
  EXPECT_NE(error_message(reset).find("sensor_invalid"), std::string::npos) << reset.dump();
  s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "fault");
  EXPECT_EQ(s["hydraulics"], "off");
  EXPECT_EQ(s["servo_mode"], "off");
  const json on = request(op, {{"cmd", "hydraulics"}, {"state", "on"}});
  EXPECT_EQ(error_code(on), "wrong_state");
  EXPECT_NE(error_message(on).find("reset the fault first"), std::string::npos) << on.dump();
  EXPECT_NE(d.log().find("fault latched: sensor_invalid"), std::string::npos) << d.log();
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::run_control_test
