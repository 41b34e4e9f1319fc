// A whole campaign on the simulated bare tables through the real servo thread: identify,
// iterate with the adaptive method, and the campaign folder as issue 7 specifies it.
// Regression: with rotation kp 10 the bare platforms rang at 30-500 Hz under earthquake drives
// (their rotational oil-column modes are high) and the campaign went 35 % -> 56 % -> 46 %.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/iterate/state_file.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"

namespace shake::daemon::campaign_bare_test {
namespace {

namespace fs = std::filesystem;

TEST(CampaignOnBareTables, AnAdaptiveCampaignWritesTheCampaignFolder) {
  const auto rig = test::shipped_rig("sim-bare.yaml");
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  SessionPlayer player(session, session.ticket());
  const fs::path out = fs::temp_directory_path() / ("shake-campaign-" + std::to_string(getpid()));
  fs::remove_all(out);

  CampaignSpec spec;
  spec.out_dir = out.string();
  spec.reference = control::synthetic_earthquake({}, 1);
  spec.reference_source = "synthetic seed 1";
  spec.method = config::IterationMethod::Adaptive;
  spec.iterations = 3;
  int events = 0;
  Campaign campaign(rig, player, [&](const std::string&, nlohmann::json) { ++events; });
  const CampaignOutcome o = campaign.run(spec);
  EXPECT_TRUE(campaign_succeeded(o.result)) << campaign_result_name(o.result) << ": " << o.reason;
  EXPECT_GT(events, 0);

  for (const char* f : {"summary.json", "reference.h5", "noise.h5", "identify.h5", "frf.csv",
                        "iter_0.h5", "learn_0.h5", "iter_3.h5", "state.h5", "campaign.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // The last control run ends the campaign: no learning run after it (a wasted table run).
  EXPECT_TRUE(fs::exists(out / "learn_2.h5"));
  EXPECT_FALSE(fs::exists(out / "learn_3.h5"));
  std::ifstream in(out / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["schema"], "shaketable.campaign.v1");
  EXPECT_EQ(s["channels"], nlohmann::json({"X1", "Y1", "Z1", "X2", "Y2", "Z2"}));
  EXPECT_EQ(s["fs_hz"], 1000.0);
  EXPECT_EQ(s["method"], "adaptive");
  EXPECT_EQ(s["frf"]["source"], "identified");
  EXPECT_EQ(s["result"], campaign_result_name(o.result));
  const auto& it = s["iterations"];
  ASSERT_EQ(it.size(), 4u);
  for (std::size_t k = 0; k < it.size(); ++k) {
    EXPECT_EQ(it[k]["k"], k);
    // D0 is one control run; each adaptive iteration adds a learning and a control run.
    EXPECT_EQ(it[k]["table_runs"], 1 + 2 * static_cast<int>(k));
    EXPECT_EQ(it[k]["rmse_rel"].size(), 6u);
    EXPECT_EQ(it[k]["rmse_abs_g"].size(), 6u);
    EXPECT_EQ(it[k]["peak_err_rel"].size(), 6u);
  }
  // The figure of merit: table runs of the first entry at or under 10, 5, 3 % (null if none).
  ASSERT_TRUE(s.contains("table_runs_to"));
  for (const auto& [key, threshold] : {std::pair{"10%", 0.10}, {"5%", 0.05}, {"3%", 0.03}}) {
    nlohmann::json expected = nullptr;
    for (const auto& e : it) {
      double worst = 0;
      for (const auto& v : e["rmse_rel"]) worst = std::max(worst, v.get<double>());
      if (worst <= threshold) {
        expected = e["table_runs"];
        break;
      }
    }
    EXPECT_EQ(s["table_runs_to"][key], expected) << key;
  }
  std::printf("bare tables, adaptive: worst-channel relative RMSE per iteration:");
  for (std::size_t k = 0; k < it.size(); ++k) {
    double worst = 0;
    for (const auto& v : it[k]["rmse_rel"]) worst = std::max(worst, v.get<double>());
    std::printf(" k%zu %.1f %%", k, 100 * worst);
  }
  std::printf("\n");
  double last = 0;
  for (const auto& v : it[3]["rmse_rel"]) last = std::max(last, v.get<double>());
  EXPECT_LE(last, 0.05) << "the bare tables must converge as the loaded rig does";
  fs::remove_all(out);
}

TEST(CampaignOnBareTables, RefusesAFolderThatHoldsACampaign) {
  const auto rig = test::shipped_rig("sim-bare.yaml");
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  SessionPlayer player(session, session.ticket());
  const fs::path out = fs::temp_directory_path() / ("shake-campaign-x-" + std::to_string(getpid()));
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << "{}";
  CampaignSpec spec;
  spec.out_dir = out.string();
  spec.reference = control::synthetic_earthquake({}, 1);
  Campaign campaign(rig, player);
  EXPECT_THROW(campaign.run(spec), std::runtime_error);
  EXPECT_EQ(session.status().tick, 0u) << "nothing moved";
  fs::remove_all(out);
}

TEST(CampaignOnBareTables, ResumeOfADamagedFolderNamesTheFile) {
  const auto rig = test::shipped_rig("sim-bare.yaml");
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  SessionPlayer player(session, session.ticket());
  const fs::path out = fs::temp_directory_path() / ("shake-campaign-d-" + std::to_string(getpid()));
  fs::create_directories(out);
  std::ofstream(out / "campaign.json") << R"({"reference_source": "x", "method": "adaptive",)";
  std::ofstream(out / "summary.json") << "{}";
  Campaign campaign(rig, player);
  try {
    campaign.resume(out.string());
    ADD_FAILURE() << "expected an error";
  } catch (const config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("campaign.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
  }
  EXPECT_EQ(session.status().tick, 0u) << "nothing moved";
  fs::remove_all(out);
}

TEST(CampaignOnBareTables, ACampaignWithLevelsResumesAtTheLevelAndRunWhereItStopped) {
  // Issue 15 (was refused: "a campaign with levels cannot be resumed yet"): levels 0.5, 1 with
  // 2 iterations each, stopped by the operator at the full level's second run (the 5th); the
  // resume plays only the full level's last two runs, from the saved states of both levels.
  const auto rig = test::shipped_rig("sim-bare.yaml");
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  const fs::path out = fs::temp_directory_path() / ("shake-campaign-l-" + std::to_string(getpid()));
  fs::remove_all(out);
  CampaignSpec spec;
  spec.out_dir = out.string();
  spec.reference = control::synthetic_earthquake({}, 1);
  spec.reference_source = "synthetic seed 1";
  spec.method = config::IterationMethod::Secant;
  spec.iterations = 2;
  spec.levels = {0.5};
  int runs = 0;
  {
    SessionPlayer player(session, session.ticket());
    Campaign campaign(rig, player, [&](const std::string& kind, nlohmann::json) {
      if (kind == "run" && ++runs == 5) session.request_stop();
    });
    const CampaignOutcome o = campaign.run(spec);
    ASSERT_EQ(o.result, CampaignResult::Aborted) << o.reason;  // what a stopped run ends in
    ASSERT_EQ(o.summary.levels.size(), 2u);
    EXPECT_EQ(o.summary.levels[0].table_runs, 3);
    EXPECT_EQ(o.summary.levels[1].table_runs, 1);
  }
  EXPECT_TRUE(fs::exists(out / "level0_state.h5"));
  EXPECT_TRUE(fs::exists(out / "state.h5"));
  // The full level's state as an earlier version wrote it (state.bin, its binary layout): a
  // folder of that version resumes too; the lower level's HDF5 state is read as it is.
  namespace it = control::iterate;
  it::save_state(it::load_state((out / "state.h5").string()), (out / "state.bin").string(),
                 it::StateEncoding::Packed);
  fs::remove(out / "state.h5");
  std::vector<int> resumed_runs;
  SessionPlayer player(session, session.ticket());
  Campaign campaign(rig, player, [&](const std::string& kind, nlohmann::json body) {
    if (kind == "run") resumed_runs.push_back(body["k"].get<int>());
  });
  const CampaignOutcome o = campaign.resume(out.string());
  ASSERT_TRUE(campaign_succeeded(o.result)) << campaign_result_name(o.result) << ": " << o.reason;
  EXPECT_EQ(resumed_runs, (std::vector<int>{1, 2})) << "only the full level's runs k = 1, 2";
  ASSERT_EQ(o.summary.levels.size(), 2u);
  EXPECT_EQ(o.summary.levels[0].table_runs, 3);
  EXPECT_EQ(o.summary.levels[1].table_runs, 3);
  EXPECT_EQ(o.summary.levels[0].worst_rmse_rel.size(), 3u);
  EXPECT_EQ(o.summary.levels[1].worst_rmse_rel.size(), 3u);
  ASSERT_EQ(o.summary.iterations.size(), 3u);
  EXPECT_EQ(o.summary.iterations.back().table_runs, 6);
  EXPECT_EQ(o.summary.resumed, 1);
  // The full level still goes on from its model: its last run is under its first.
  EXPECT_LT(o.summary.iterations[2].worst_rmse_rel(), o.summary.iterations[0].worst_rmse_rel());
  fs::remove_all(out);
}

}  // namespace
}  // namespace shake::daemon::campaign_bare_test
