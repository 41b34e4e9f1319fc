// Drive iteration on a shipped real record at full length (issue 15): El Centro 1940 (NGA-West2,
// 180 / 270 / UP, 55.9 s conditioned) as six channels, table 2 the same 0.1 s later, on the
// loaded simulated rig through the real servo thread in virtual time. The figure of merit is
// the table runs a campaign spends (summary.json's table_runs_to).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "control/identify/frf_csv.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"
#include "support/el_centro_reference.hpp"
#include "support/identified_frf.hpp"

namespace shake::daemon::iteration_real_records_test {
namespace {

namespace fs = std::filesystem;
using config::IterationMethod;

class RealRecord : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("shake-real-record-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    rig_ = new config::RigConfig(test::shipped_rig("sim.yaml"));
    reference_ = new control::Reference(test::el_centro_reference(*rig_));
    for (const char* name : {"sim.yaml", "sim-bare.yaml"}) {
      control::save_frf_csv(frf_path(name), test::identified_frf(test::shipped_rig(name)));
    }
    session_ = new RigSession(*rig_, true);
    ASSERT_TRUE(session_->start().ok());
    ASSERT_EQ(session_->hydraulics_on(session_->ticket()).result, HydraulicsOn::Result::Reached);
  }
  static void TearDownTestSuite() {
    delete session_;
    delete reference_;
    delete rig_;
    fs::remove_all(dir_);
  }
  static std::string frf_path(const std::string& name) {
    return (dir_ / (name + ".frf.csv")).string();
  }

  static CampaignOutcome campaign(const std::string& label, IterationMethod method, int iterations,
                                  const std::string& frf, std::optional<double> gain = {}) {
    CampaignSpec spec;
    spec.out_dir = (dir_ / label).string();
    spec.reference = *reference_;
    spec.reference_source = "El Centro 1940";
    spec.frf_path = frf;
    spec.method = method;
    spec.iterations = iterations;
    spec.gain = gain;
    SessionPlayer player(*session_, session_->ticket());
    Campaign c(*rig_, player);
    CampaignOutcome out = c.run(spec);
    std::printf("%-22s %-9s", label.c_str(), campaign_result_name(out.result));
    for (const auto& e : out.summary.iterations) {
      std::printf(" %.1f%%(%d)", 100 * e.worst_rmse_rel(), e.table_runs);
    }
    std::printf("\n");
    return out;
  }
  /// Worst channel's rmse_rel at cumulative table run `runs` (the last entry at or before it).
  static double worst_at(const CampaignOutcome& o, int runs, bool horizontal_only = false) {
    double w = 1e9;
    for (const auto& e : o.summary.iterations) {
      if (e.table_runs > runs) break;
      double x = 0;
      for (std::size_t c = 0; c < e.rmse_rel.size(); ++c) {
        if (horizontal_only && c % 3 == 2) continue;
        x = std::max(x, e.rmse_rel[c]);
      }
      w = x;
    }
    return w;
  }

  static inline fs::path dir_;
  static inline config::RigConfig* rig_ = nullptr;
  static inline control::Reference* reference_ = nullptr;
  static inline RigSession* session_ = nullptr;
};

TEST_F(RealRecord,
       AccurateFrfSecantReachesFivePercentThreeRunsAfterD0AheadOfTraditionalAndAdaptive) {
  const auto secant = campaign("secant", IterationMethod::Secant, 3, frf_path("sim.yaml"));
  const auto trad =
      campaign("traditional-0.7", IterationMethod::Traditional, 3, frf_path("sim.yaml"), 0.7);
  const auto adaptive = campaign("adaptive", IterationMethod::Adaptive, 3, frf_path("sim.yaml"));
  ASSERT_EQ(secant.summary.iterations.size(), 4u) << secant.reason;
  ASSERT_EQ(trad.summary.iterations.size(), 4u) << trad.reason;
  ASSERT_EQ(adaptive.summary.iterations.size(), 4u) << adaptive.reason;
  // The goal: every channel <= 5 % within 3 table runs after D0's (4.2 % at run 4).
  EXPECT_LE(worst_at(secant, 4), 0.05);
  const auto secant_to5 = table_runs_to(secant.summary, 0.05);
  ASSERT_TRUE(secant_to5.has_value());
  EXPECT_LE(*secant_to5, 4);
  // Never later to 5 % than traditional alpha 0.7 (the best of 0.2 / 0.5 / 0.7 here; it is
  // not there within these 4 runs), below it at 4 runs (4.2 against 5.2 %), and better at 4
  // runs than the paper's method after 7.
  const auto trad_to5 = table_runs_to(trad.summary, 0.05);
  if (trad_to5) {
    EXPECT_LE(*secant_to5, *trad_to5);
  }
  EXPECT_LT(worst_at(secant, 4), worst_at(trad, 4));
  EXPECT_LT(worst_at(secant, 4), worst_at(adaptive, 7));
  // The summary's figure of merit is that of the entries.
  const auto to10 = table_runs_to(secant.summary, 0.10);
  ASSERT_TRUE(to10.has_value());
  EXPECT_LE(worst_at(secant, *to10), 0.10);
  EXPECT_GT(worst_at(secant, *to10 - 1), 0.10);
}

TEST_F(RealRecord, BareTableFrfSecantReachesFivePercentWithinSevenRuns) {
  const auto secant =
      campaign("secant-bare", IterationMethod::Secant, 6, frf_path("sim-bare.yaml"));
  const auto adaptive =
      campaign("adaptive-bare", IterationMethod::Adaptive, 3, frf_path("sim-bare.yaml"));
  ASSERT_EQ(secant.summary.iterations.size(), 7u) << secant.reason;
  ASSERT_EQ(adaptive.summary.iterations.size(), 4u) << adaptive.reason;
  EXPECT_LE(worst_at(secant, 7), 0.05);        // the issue's <= 5 % within 7 runs (2.8 %)
  EXPECT_LE(worst_at(secant, 4, true), 0.05);  // horizontally already at 4
  EXPECT_LT(worst_at(secant, 4), worst_at(adaptive, 7));
  // No run worse than the last by more than 5 %, or at the floor by more than half a point
  // (a run's own in-band noise is 1.1 % of Z's RMS; before the band prior runs 6 and 7 read
  // 2.95 % then 3.10 %).
  for (std::size_t k = 1; k < secant.summary.iterations.size(); ++k) {
    const double last = secant.summary.iterations[k - 1].worst_rmse_rel();
    EXPECT_LE(secant.summary.iterations[k].worst_rmse_rel(), std::max(1.05 * last, last + 0.005))
        << "iteration " << k;
  }
}

}  // namespace
}  // namespace shake::daemon::iteration_real_records_test
