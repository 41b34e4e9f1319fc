// Drive iteration on the flexible bridge deck (config/sim-flexible.yaml: the 13 t deck with its
// bending and torsion modes in 2-12 Hz) through the real servo thread in virtual time, with
// the FRF of the bare tables as the model: what Eq. 13 (shakectl frf compare) predicts of
// traditional alpha 0.1 on it, and what the campaigns do. Also level-up (campaign --levels)
// on the same rig.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_model_error.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"
#include "support/identified_frf.hpp"
#include "support/shipped_record_reference.hpp"

namespace shake::daemon::flexible_specimen_test {
namespace {

namespace fs = std::filesystem;
using config::IterationMethod;

class FlexibleDeck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("shake-flexible-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    rig_ = new config::RigConfig(test::shipped_rig("sim-flexible.yaml"));
    reference_ = new control::Reference(control::synthetic_earthquake({}, 1));
    for (const char* name : {"sim-flexible.yaml", "sim-bare.yaml"}) {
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
                                  const std::string& frf, std::optional<double> gain = {},
                                  std::vector<double> levels = {},
                                  const control::Reference* reference = nullptr) {
    CampaignSpec spec;
    spec.out_dir = (dir_ / label).string();
    spec.reference = reference != nullptr ? *reference : *reference_;
    spec.reference_source = reference != nullptr ? label : "synthetic seed 1";
    spec.frf_path = frf;
    spec.method = method;
    spec.iterations = iterations;
    spec.gain = gain;
    spec.levels = std::move(levels);
    SessionPlayer player(*session_, session_->ticket());
    Campaign c(*rig_, player);
    CampaignOutcome out = c.run(spec);
    std::printf("%-24s %-9s", label.c_str(), campaign_result_name(out.result));
    for (const auto& l : out.summary.levels) {
      std::printf(" [level %.2f: %d runs]", l.level, l.table_runs);
    }
    for (const auto& e : out.summary.iterations) {
      std::printf(" %.1f%%(%d)", 100 * e.worst_rmse_rel(), e.table_runs);
    }
    std::printf("\n");
    return out;
  }
  static double worst(const CampaignOutcome& o, std::size_t k) {
    return o.summary.iterations.at(k).worst_rmse_rel();
  }

  static inline fs::path dir_;
  static inline config::RigConfig* rig_ = nullptr;
  static inline control::Reference* reference_ = nullptr;
  static inline RigSession* session_ = nullptr;
};

/// Eq. 13 per band, as `shakectl frf compare --rows-hz` prints it.
void print_bands(const control::ModelError& e, const std::vector<std::array<double, 2>>& bands) {
  for (const auto& b : bands) {
    double phase = 0, lo = 1e9, hi = 0, radius = 0;
    for (Eigen::Index l = 0; l < e.f_hz.size(); ++l) {
      if (e.f_hz[l] < b[0] || e.f_hz[l] >= b[1]) continue;
      phase = std::max(phase, e.max_phase_deg[l]);
      lo = std::min(lo, e.min_gain[l]);
      hi = std::max(hi, e.max_gain[l]);
      radius = std::max(radius, e.radius[l]);
    }
    std::printf("  %5.1f-%4.1f Hz: phase <= %5.1f deg, |lambda| %.2f-%.2f, radius <= %.3f\n", b[0],
                b[1], phase, lo, hi, radius);
  }
}

TEST_F(FlexibleDeck, BareTableFrfWhatEq13PredictsAndWhatTheMethodsDo) {
  const control::ModelError predicted =
      control::model_error(control::load_frf_csv(frf_path("sim-flexible.yaml")),
                           control::load_frf_csv(frf_path("sim-bare.yaml")),
                           {.alpha = 0.1, .band_hz = rig_->iteration.band_hz});
  std::printf("bare-table FRF on the flexible deck, alpha 0.1: %ld diverging lines of %ld\n",
              static_cast<long>(predicted.diverging_lines()),
              static_cast<long>(predicted.f_hz.size()));
  print_bands(
      predicted,
      {{0.1, 2}, {2, 4}, {4, 6}, {6, 8}, {8, 10}, {10, 12}, {12, 14}, {14, 17}, {17, 20.01}});
  const auto trad = campaign("traditional-bare-0.1", IterationMethod::Traditional, 10,
                             frf_path("sim-bare.yaml"), 0.1);
  const auto adaptive =
      campaign("adaptive-bare", IterationMethod::Adaptive, 5, frf_path("sim-bare.yaml"));
  const auto secant =
      campaign("secant-bare", IterationMethod::Secant, 6, frf_path("sim-bare.yaml"));
  ASSERT_EQ(trad.summary.iterations.size(), 11u) << trad.reason;
  ASSERT_EQ(adaptive.summary.iterations.size(), 6u) << adaptive.reason;
  ASSERT_EQ(secant.summary.iterations.size(), 7u) << secant.reason;
  // Eq. 13: under this servo loop the deck's modes turn the error matrix by at most ~70
  // degrees (8-12 Hz), so every line's radius is below 1 and alpha 0.1 converges, no line
  // faster than the smallest radius nor slower than the largest: after 10 iterations the
  // error is between those two powers of it (the noise floor is far below these errors).
  EXPECT_EQ(predicted.diverging_lines(), 0);
  EXPECT_EQ(predicted.uncorrected_lines(), 0);
  EXPECT_LT(predicted.max_phase_deg.maxCoeff(), 90.0);
  const double shrink = worst(trad, 10) / worst(trad, 0);
  const double fastest = std::pow(predicted.radius.minCoeff(), 10);
  const double slowest = std::pow(predicted.radius.maxCoeff(), 10);
  std::printf("traditional 0.1: error x%.3f in 10 iterations; Eq. 13 bounds x%.3f-x%.3f\n", shrink,
              fastest, slowest);
  EXPECT_GT(shrink, fastest);
  EXPECT_LT(shrink, slowest);
  EXPECT_GT(worst(trad, 10), 0.10) << "slow: still above 10 % after 11 runs";
  // The goal for a bare-table FRF (<= 5 % within 7 runs) by both other methods, and
  // the secant method per table run ahead of the paper's (measured 3.3 % at 4 runs, 2.1 % at
  // 5, against adaptive's 3.8 % at 5).
  const auto at_run = [](const CampaignOutcome& o, int runs) {
    double w = 1e9;
    for (const auto& e : o.summary.iterations) {
      if (e.table_runs <= runs) w = e.worst_rmse_rel();
    }
    return w;
  };
  EXPECT_LE(at_run(secant, 4), 0.05);
  EXPECT_LE(at_run(adaptive, 7), 0.05);
  EXPECT_LT(at_run(secant, 5), at_run(adaptive, 5));
}

TEST_F(FlexibleDeck, LevelsCarryTheDriveAndModelUpAndReportTheirRuns) {
  // campaign --levels 0.25,0.5 (1 appended): each level its first run and 2 more; the full
  // level starts from what 0.5 ended with, so its first run is already far better than the
  // D0 of the same FRF at full level, without a full-level run spent on the large error.
  const auto fresh =
      campaign("secant-bare-d0", IterationMethod::Secant, 0, frf_path("sim-bare.yaml"));
  const auto levels = campaign("secant-bare-levels", IterationMethod::Secant, 2,
                               frf_path("sim-bare.yaml"), {}, {0.25, 0.5});
  ASSERT_EQ(levels.result, CampaignResult::Completed) << levels.reason;
  const auto& s = levels.summary;
  ASSERT_EQ(s.levels.size(), 3u);
  EXPECT_DOUBLE_EQ(s.levels[0].level, 0.25);
  EXPECT_DOUBLE_EQ(s.levels[2].level, 1.0);
  for (const auto& l : s.levels) {
    EXPECT_EQ(l.table_runs, 3) << "level " << l.level;
    EXPECT_EQ(l.worst_rmse_rel.size(), 3u);
  }
  ASSERT_EQ(s.levels[0].iterations.size(), 3u);
  EXPECT_EQ(s.levels[1].iterations.front().table_runs, 4);  // cumulative over the campaign
  EXPECT_TRUE(s.levels[2].iterations.empty());              // the full level's are `iterations`
  ASSERT_EQ(s.iterations.size(), 3u);
  EXPECT_EQ(s.iterations.front().table_runs, 7);
  EXPECT_EQ(s.iterations.back().table_runs, 9);
  EXPECT_DOUBLE_EQ(s.levels[2].worst_rmse_rel.front(), s.iterations.front().worst_rmse_rel());
  EXPECT_LT(worst(levels, 0), 0.5 * worst(fresh, 0));
  // The folder: lower levels' runs under their own names, the full level's as always, and the
  // levels read back from summary.json.
  const fs::path out = levels.out_dir;
  EXPECT_TRUE(fs::exists(out / "level0_iter_0.h5"));
  EXPECT_TRUE(fs::exists(out / "level1_iter_2.h5"));
  EXPECT_TRUE(fs::exists(out / "iter_2.h5"));
  EXPECT_FALSE(fs::exists(out / "level2_iter_0.h5"));
  const std::string path = (out / "summary.json").string();
  const CampaignSummary back =
      summary_from_json(nlohmann::json::parse(control::read_text_file(path)), path);
  ASSERT_EQ(back.levels.size(), 3u);
  EXPECT_EQ(back.levels[1].iterations.size(), 3u);
  EXPECT_EQ(back.levels[2].table_runs, 3);
}

TEST(CampaignLevels, MustIncreaseWithinZeroToOneAndEndAtFullLevel) {
  EXPECT_EQ(campaign_levels({}), std::vector<double>{1.0});
  EXPECT_EQ(campaign_levels({0.25, 0.5}), (std::vector<double>{0.25, 0.5, 1.0}));
  EXPECT_EQ(campaign_levels({0.5, 1.0}), (std::vector<double>{0.5, 1.0}));
  EXPECT_THROW(campaign_levels({0.5, 0.25}), std::invalid_argument);
  EXPECT_THROW(campaign_levels({0.5, 0.5}), std::invalid_argument);
  EXPECT_THROW(campaign_levels({0.0}), std::invalid_argument);
  EXPECT_THROW(campaign_levels({1.5}), std::invalid_argument);
  // As the operator types them (`campaign --levels 0.25,0.5`).
  EXPECT_EQ(parse_campaign_levels("0.25,0.5"), (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(parse_campaign_levels("0.5, 1"), (std::vector<double>{0.5, 1.0}));
  EXPECT_THROW(parse_campaign_levels("0.25,,0.5"), std::invalid_argument);
  EXPECT_THROW(parse_campaign_levels("0.5,0.25"), std::invalid_argument);
  try {
    parse_campaign_levels("0.25,half");
    ADD_FAILURE() << "accepted 'half'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'half'"), std::string::npos) << e.what();
  }
  try {
    campaign_levels({0.25, 1.2});
    ADD_FAILURE() << "accepted 1.2";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1.2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("position 2"), std::string::npos) << e.what();
  }
}

// Issue 15's bare-FRF goal on every shipped record at full length: the deck's modes in the
// control band, the model from the tables without it. El Centro read 20.8, 14.3, 6.5, 4.2 % at
// runs 1-4 before the servo's friction feed-forward.
class FlexibleDeckRecord : public FlexibleDeck,
                           public ::testing::WithParamInterface<const char*> {};

TEST_P(FlexibleDeckRecord, TheBareTableFrfReachesFivePercentWithinSevenRuns) {
  const control::Reference reference =
      test::shipped_record_reference(*rig_, test::shipped_record(GetParam()));
  const auto o = campaign(std::string("secant-bare-") + GetParam(), IterationMethod::Secant, 6,
                          frf_path("sim-bare.yaml"), {}, {}, &reference);
  ASSERT_EQ(o.summary.iterations.size(), 7u) << o.reason;
  EXPECT_TRUE(campaign_succeeded(o.result)) << o.reason;
  std::printf("%-10s flexible deck, bare-table FRF:", GetParam());
  for (const auto& e : o.summary.iterations) {
    std::printf(" %.1f%%(%d)", 100 * e.worst_rmse_rel(), e.table_runs);
  }
  std::printf("\n");
  const auto to5 = table_runs_to(o.summary, 0.05);
  ASSERT_TRUE(to5.has_value());
  EXPECT_LE(*to5, 7);
}

INSTANTIATE_TEST_SUITE_P(Every, FlexibleDeckRecord,
                         ::testing::Values("elcentro", "lomaprieta", "kobe", "northridge"),
                         [](const auto& case_info) { return std::string(case_info.param); });

}  // namespace
}  // namespace shake::daemon::flexible_specimen_test
