// A whole campaign through the socket of the real daemon: with raw JSON lines (as any client
// or socat would send them) and with shakectl; the campaign folder contract.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>

#include "control/io/sha256.hpp"
#include "control/io/signal_file.hpp"
#include "daemon_process.hpp"

namespace shake::test::campaign_socket_test {
namespace {

/// The folder contract of issue 7 for a campaign of `iterations` control iterations.
void expect_campaign_folder(const fs::path& out, const std::string& method, int iterations,
                            const std::string& frf_source) {
  for (const char* f :
       {"summary.json", "campaign.json", "reference.h5", "noise.h5", "frf.csv", "state.h5"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  if (frf_source == "identified") {
    const fs::path f = out / "identify.h5";
    EXPECT_EQ(control::read_signal_file(f.string(), "drive").samples.rows(),
              control::read_signal_file(f.string(), "response").samples.rows());
  }
  const json s = json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(s["schema"], "shaketable.campaign.v1");
  EXPECT_EQ(s["channels"], json({"X1", "Y1", "Z1", "X2", "Y2", "Z2"}));
  EXPECT_EQ(s["fs_hz"], 1000.0);
  EXPECT_EQ(s["method"], method);
  // Only the gain the method uses.
  EXPECT_EQ(s.contains("gain"), method == "traditional") << s.dump();
  EXPECT_EQ(s.contains("learning_gain"), method == "adaptive") << s.dump();
  EXPECT_EQ(s.contains("secant_first_gain"), method == "secant") << s.dump();
  EXPECT_EQ(s["frf"]["source"], frf_source);
  EXPECT_TRUE(s["frf"]["path"].is_string());
  EXPECT_TRUE(s["result"] == "completed" || s["result"] == "converged") << s["result"];
  const auto& it = s["iterations"];
  ASSERT_EQ(it.size(), static_cast<std::size_t>(iterations + 1));
  for (int k = 0; k <= iterations; ++k) {
    const auto& e = it[static_cast<std::size_t>(k)];
    EXPECT_EQ(e["k"], k);
    // adaptive: a learning and a control run per iteration; traditional: one control run
    EXPECT_EQ(e["table_runs"], method == "adaptive" ? 1 + 2 * k : 1 + k);
    for (const char* key : {"rmse_abs_g", "rmse_rel", "peak_err_rel"}) {
      ASSERT_EQ(e[key].size(), 6u) << key;
      for (const auto& v : e[key]) EXPECT_TRUE(v.is_number()) << key << " " << v;
    }
    for (const auto& v : e["rmse_rel"]) EXPECT_GE(v.get<double>(), 0.0);
    const fs::path f = out / ("iter_" + std::to_string(k) + ".h5");
    for (const char* kind : {"drive", "response"}) {
      const control::Signals signals = control::read_signal_file(f.string(), kind);
      EXPECT_EQ(signals.channels, s["channels"].get<std::vector<std::string>>()) << f;
      EXPECT_EQ(signals.fs_hz, 1000.0) << f;
      EXPECT_EQ(signals.unit, std::string(kind) == "drive" ? "m" : "g") << f;
    }
  }
}

TEST(DaemonCampaign, AWholeCampaignWithRawJsonLines) {
  DaemonProcess d;
  const std::string ref = d.make_reference();
  UnixClient events(d.socket());
  UnixClient c(d.socket());
  UnixClient mon(d.socket());
  ASSERT_TRUE(c.connected() && events.connected() && mon.connected());
  ASSERT_EQ(request(events, {{"id", "s"}, {"cmd", "subscribe"}})["ok"], true);

  const json on = request(c, {{"id", 1}, {"cmd", "hydraulics"}, {"state", "on"}});
  ASSERT_EQ(on["ok"], true) << on.dump();
  EXPECT_EQ(on["id"], 1);
  EXPECT_GT(on["supply_pressure_mpa"].get<double>(), 0.95 * 25.0) << "replies at high pressure";
  EXPECT_EQ(request(c, {{"id", 2}, {"cmd", "status"}})["state"], "armed");

  // A live view of two signals at 100 Hz while the campaign runs.
  const json m = request(mon, {{"id", 3},
                               {"cmd", "monitor"},
                               {"signals", {"X1.drive", "T1_X1.valve"}},
                               {"rate_hz", 100},
                               {"duration_s", 3.0}});
  ASSERT_EQ(m["ok"], true) << m.dump();
  EXPECT_EQ(m["decimation"], 10);

  const fs::path out = d.dir() / "campaign";
  const json r = request(c, {{"id", "camp"},
                             {"cmd", "campaign"},
                             {"reference", ref},
                             {"identify", true},
                             {"method", "adaptive"},
                             {"iterations", 2},
                             {"out", out.string()}});
  ASSERT_EQ(r["ok"], true) << r.dump() << "\n" << d.log();
  EXPECT_EQ(r["id"], "camp");
  EXPECT_EQ(r["out"], out.string());
  EXPECT_EQ(r["iterations"], 3);
  expect_campaign_folder(out, "adaptive", 2, "identified");

  // The event stream: state changes, run progress, iteration results, the job's end.
  std::set<std::string> kinds, states;
  int iterations = 0;
  wait_event(events, [&](const json& e) {
    kinds.insert(e["event"].get<std::string>());
    if (e["event"] == "state") states.insert(e["state"].get<std::string>());
    if (e["event"] == "iteration") ++iterations;
    return e["event"] == "job" && e["job"] == "campaign";
  });
  for (const char* k : {"state", "progress", "run", "iteration", "job"}) {
    EXPECT_TRUE(kinds.count(k)) << k;
  }
  EXPECT_TRUE(states.count("running") && states.count("computing") && states.count("armed"));
  EXPECT_EQ(iterations, 3);

  // Monitor samples: decimated on the rig's tick grid, two values each.
  std::uint64_t samples = 0, last_tick = 0;
  bool on_grid = true;
  wait_event(mon, [&](const json& e) {
    if (e["event"] == "sample") {
      const auto tick = e["tick"].get<std::uint64_t>();
      if (samples > 0 && (tick <= last_tick || (tick - last_tick) % 10 != 0)) on_grid = false;
      last_tick = tick;
      EXPECT_EQ(e["values"].size(), 2u);
      ++samples;
    }
    return e["event"] == "monitor_end";
  });
  EXPECT_GT(samples, 20u);
  EXPECT_TRUE(on_grid);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonCampaign, AWholeCampaignWithShakectl) {
  DaemonProcess d;
  d.make_reference();
  const auto on = d.ctl("hydraulics on");
  ASSERT_EQ(on.exit_code, 0) << on.output;
  // Relative paths: shakectl makes them absolute (the daemon runs elsewhere).
  const auto r = d.ctl(
      "campaign --reference ref.csv --identify --save-frf saved_frf.csv --method traditional "
      "--iterations 2 --gain 0.5 --out camp");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  EXPECT_NE(r.output.find("campaign completed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find((d.dir() / "camp").string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << "no progress bar without a terminal";
  expect_campaign_folder(d.dir() / "camp", "traditional", 2, "identified");
  EXPECT_TRUE(fs::exists(d.dir() / "saved_frf.csv"));
  const json summary = json::parse(read_file(d.dir() / "camp" / "summary.json"));
  EXPECT_EQ(summary["gain"], 0.5);
  // Provenance (issue 25): the folder says what made it, and keeps the configuration it ran with.
  const json& p = summary["provenance"];
  EXPECT_EQ(p["software"]["name"], "shaketable") << p.dump();
  EXPECT_FALSE(p["software"]["version"].get<std::string>().empty());
  EXPECT_FALSE(p["software"]["git_revision"].get<std::string>().empty());
  EXPECT_TRUE(std::regex_match(p["started_utc"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << p.dump();
  EXPECT_FALSE(p["host"].get<std::string>().empty());
  EXPECT_FALSE(p["user"].get<std::string>().empty());
  EXPECT_EQ(p["rig"], "two 6-DOF tables, bare (simulated)");
  EXPECT_EQ(p["config"]["file"], d.rig());
  EXPECT_EQ(read_file(d.dir() / "camp" / "config.yaml"), read_file(d.rig()));
  EXPECT_EQ(p["config"]["sha256"], control::sha256_hex(read_file(d.rig())));
  // The reference's and the FRF's record; the noise floor per channel against the reference.
  EXPECT_EQ(p["reference"]["source"], (d.dir() / "ref.csv").string()) << p.dump();
  EXPECT_EQ(p["reference"]["conditioning"]["applied"], false) << "ref.csv is conditioned";
  EXPECT_EQ(p["frf"]["source"], "identified");
  EXPECT_EQ(p["frf"]["coherence_warnings"],
            summary.value("identification_warnings", json::array()));
  ASSERT_EQ(summary["noise_floor"].size(), 6u) << summary.dump();
  for (const auto& c : summary["noise_floor"]) {
    EXPECT_GT(c["noise_rms_g"].get<double>(), 0.0) << c.dump();
    EXPECT_GT(c["reference_rms_g"].get<double>(), c["noise_rms_g"].get<double>()) << c.dump();
  }
  // Each run file keeps what every actuator did, and the same provenance on its root.
  for (const char* run : {"noise.h5", "identify.h5", "iter_2.h5"}) {
    const std::string file = (d.dir() / "camp" / run).string();
    const auto sets = control::signal_file_datasets(file);
    for (const char* set : {"actuator_displacement", "actuator_command", "load_pressure",
                            "valve_command", "supply_pressure"}) {
      EXPECT_NE(std::find(sets.begin(), sets.end(), set), sets.end()) << run << " " << set;
    }
    const control::Signals valves = control::read_signal_file(file, "valve_command");
    EXPECT_EQ(valves.channels.size(), 16u) << run;
    EXPECT_EQ(valves.fs_hz, 1000.0) << run;
    const control::FileAttributes attrs = control::signal_file_attributes(file);
    const auto attr = [&](const std::string& key) {
      for (const auto& [k, v] : attrs) {
        if (k == key) return v;
      }
      return std::string("(missing)");
    };
    EXPECT_EQ(attr("provenance.software.git_revision"),
              p["software"]["git_revision"].get<std::string>())
        << run;
    EXPECT_EQ(attr("provenance.config.sha256"), p["config"]["sha256"].get<std::string>()) << run;
    EXPECT_EQ(json::parse(attr("provenance")), p) << run;
  }

  // The folder read back offline.
  const auto shown =
      run_process(std::string(SHAKECTL) + " results show " + (d.dir() / "camp").string());
  EXPECT_EQ(shown.exit_code, 0) << shown.output;
  EXPECT_NE(shown.output.find("traditional, FRF identified, result completed"), std::string::npos)
      << shown.output;
  EXPECT_NE(shown.output.find("\n   2          3 "), std::string::npos) << shown.output;
  EXPECT_EQ(run_process(std::string(SHAKECTL) + " results show " + d.dir().string()).exit_code, 2);

  // The identified FRF from the file, straight into the next campaign.
  const auto again = d.ctl(
      "--json campaign --reference ref.csv --frf saved_frf.csv --method adaptive --iterations 1 "
      "--out camp2");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const json reply = json::parse(again.output);
  EXPECT_EQ(reply["ok"], true);
  expect_campaign_folder(d.dir() / "camp2", "adaptive", 1, "file");

  // A reference from `reference build` is used as it is (not conditioned twice).
  const auto loaded = d.ctl("--json load-reference ref.csv");
  ASSERT_EQ(loaded.exit_code, 0) << loaded.output;
  EXPECT_EQ(json::parse(loaded.output)["conditioned"], "already");
  const auto rows = [](const std::string& text) {
    return std::count(text.begin(), text.end(), '\n');
  };
  EXPECT_EQ(control::read_signal_file((d.dir() / "camp" / "reference.h5").string(), "reference")
                    .samples.rows() +
                1,
            rows(read_file(d.dir() / "ref.csv")));

  // The last drive is the current one: play it once.
  const auto play = d.ctl("play");
  EXPECT_EQ(play.exit_code, 0) << play.output;
  const auto status = d.ctl("--json status");
  ASSERT_EQ(status.exit_code, 0);
  const json s = json::parse(status.output);
  EXPECT_EQ(s["state"], "armed");
  EXPECT_EQ(s["last_job"]["job"], "play");
  EXPECT_EQ(d.ctl("hydraulics off").exit_code, 0);
  EXPECT_EQ(json::parse(d.ctl("--json status").output)["state"], "idle");
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonCampaign, ShakectlDrawsAProgressBarOnATerminal) {
  if (run_process("command -v script").exit_code != 0) GTEST_SKIP() << "needs script(1)";
  DaemonProcess d;
  d.make_reference();
  ASSERT_EQ(d.ctl("hydraulics on").exit_code, 0);
  // script(1) gives shakectl a pseudo-terminal; stderr then carries the bar.
  const auto r = run_process("cd " + d.dir().string() + " && script -qec '" + SHAKECTL +
                             " --socket " + d.socket() +
                             " campaign --reference ref.csv --identify --method traditional"
                             " --iterations 1 --out camp' /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("excitation"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("100 %"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("iteration 1: 2 table runs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("campaign completed"), std::string::npos) << r.output;
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::campaign_socket_test
