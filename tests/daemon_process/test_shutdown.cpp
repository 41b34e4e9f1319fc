// Ending the daemon: SIGTERM during a run ramps it down and exits 0 with the valves at null;
// SIGKILL mid-campaign loses at most the run in progress, and `campaign --resume` finishes
// with every completed iteration intact.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "control/io/file_seal.hpp"
#include "control/io/signal_file.hpp"
#include "daemon_process.hpp"

namespace shake::test::shutdown_test {
namespace {

TEST(DaemonShutdown, SigtermDuringARunExitsZeroWithValvesAtNull) {
  DaemonProcess d;
  const std::string ref = d.make_reference(4.0);
  UnixClient c(d.socket());
  UnixClient events(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const fs::path out = d.dir() / "camp";
  c.send_line(json{{"id", 1},
                   {"cmd", "campaign"},
                   {"reference", ref},
                   {"identify", true},
                   {"method", "adaptive"},
                   {"iterations", 5},
                   {"out", out.string()}}
                  .dump());
  // Into the first control run, half-way.
  ASSERT_TRUE(wait_event(events, [](const json& e) {
    return e["event"] == "progress" && e["stage"] == "iter_0" && e["fraction"] > 0.5;
  }));
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
  const std::string log = d.log();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("last \\|valve command\\| max ([0-9.]+)")))
      << log;
  EXPECT_EQ(std::stod(m[1]), 0.0) << "valves at null";
  EXPECT_NE(log.find("SIGTERM: shutting down"), std::string::npos);
  EXPECT_NE(log.find("hydraulics off"), std::string::npos);
  const json s = json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(s["result"], "aborted") << s.dump();
  EXPECT_NE(s["reason"].get<std::string>().find("stopped"), std::string::npos)
      << "ramped down (stop), not cut: " << s["reason"];
}

TEST(DaemonShutdown, SigkillMidCampaignThenResumeKeepsEveryCompletedIteration) {
  DaemonProcess d;
  const std::string ref = d.make_reference(3.0);
  const fs::path out = d.dir() / "camp";
  {
    UnixClient c(d.socket());
    UnixClient events(d.socket());
    ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
    ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
    c.send_line(json{{"id", 1},
                     {"cmd", "campaign"},
                     {"reference", ref},
                     {"identify", true},
                     {"method", "adaptive"},
                     {"iterations", 3},
                     {"out", out.string()}}
                    .dump());
    ASSERT_TRUE(wait_event(events, [](const json& e) {
      return e["event"] == "progress" && e["stage"] == "iter_2" && e["fraction"] > 0.3;
    }));
    EXPECT_EQ(d.stop(SIGKILL), 128 + SIGKILL);
  }
  // The kill lands a moment after iter_2's progress event. On a virtual clock the rest of that
  // run can finish first (CI saw k = 2 complete), so the test takes what completed from the
  // folder: two or three iterations, and the run after them lost.
  const json before = json::parse(read_file(out / "summary.json"));
  const std::size_t done = before["iterations"].size();
  ASSERT_TRUE(done == 2u || done == 3u) << "k = 0, 1 completed; k = 2 was playing: " << done;
  EXPECT_EQ(before["result"], "running");
  std::vector<std::string> runs;
  for (std::size_t k = 0; k < done; ++k) {
    runs.push_back(read_file(out / ("iter_" + std::to_string(k) + ".h5")));
  }
  EXPECT_FALSE(fs::exists(out / ("iter_" + std::to_string(done) + ".h5")))
      << "the run in progress is lost";

  d.start();
  ASSERT_EQ(d.ctl("hydraulics on").exit_code, 0);
  const auto r = d.ctl("campaign --resume camp");
  ASSERT_EQ(r.exit_code, 0) << r.output << d.log();
  const json after = json::parse(read_file(out / "summary.json"));
  ASSERT_EQ(after["iterations"].size(), 4u);
  EXPECT_EQ(after["resumed"], 1);
  for (std::size_t k = 0; k < done; ++k) {
    EXPECT_EQ(after["iterations"][k], before["iterations"][k]) << "iteration " << k << " intact";
    EXPECT_EQ(read_file(out / ("iter_" + std::to_string(k) + ".h5")), runs[k]) << "iter_" << k;
  }
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(after["iterations"][k]["k"], k);
  EXPECT_EQ(after["iterations"][3]["table_runs"], 7);
  EXPECT_TRUE(fs::exists(out / "iter_3.h5"));

  // A campaign folder whose reference no longer has the rig's channels is refused by name
  // (the file sealed as the daemon's own: what an unsealed one meets is test_resume_checks').
  const control::FileSeal seal =
      control::FileSeal::load_or_create((d.dir() / "data" / ".file-seal-key").string());
  const fs::path copy = out.parent_path() / "camp-copy";
  fs::copy(out, copy);
  const std::string reference = (copy / "reference.h5").string();
  const control::Signals kept = control::read_signal_file(reference, "reference");
  control::write_signal_file(
      reference, "reference", {"X1", "Y1", "Z1", "X2", "Y2", "Q2"}, kept.fs_hz,
      {{"reference", "g", control::SampleFormat::Float64, kept.samples}}, &seal);
  const auto refused = d.ctl("campaign --resume camp-copy");
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("reference.h5: its channels [X1 Y1 Z1 X2 Y2 Q2] do not match the "
                                "rig's [X1 Y1 Z1 X2 Y2 Z2]"),
            std::string::npos)
      << refused.output;
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::shutdown_test
