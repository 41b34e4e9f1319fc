// Drive iteration closed around the simulated rig (issue 6's acceptance figures): the default
// synthetic reference (20 s, +-0.4 g, 0.1-20 Hz), the real servo thread in virtual time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_model_error.hpp"
#include "control/identify/frf_perturb.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"
#include "support/identified_frf.hpp"

namespace shake::daemon::campaign_closed_loop_test {
namespace {

namespace fs = std::filesystem;

/// Every campaign of this file runs on one pressurised rig, one reference and two FRFs
/// identified once: on the rig itself (accurate) and on the bare tables (large error).
class ClosedLoop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("shake-closed-loop-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    rig_ = new config::RigConfig(test::shipped_rig("sim.yaml"));
    reference_ = new control::Reference(control::synthetic_earthquake({}, 1));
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

  static CampaignOutcome campaign(const std::string& label, config::IterationMethod method,
                                  int iterations, const std::string& frf,
                                  std::optional<double> gain = std::nullopt) {
    CampaignSpec spec;
    spec.out_dir = (dir_ / label).string();
    spec.reference = *reference_;
    spec.reference_source = "synthetic seed 1";
    spec.frf_path = frf;
    spec.method = method;
    spec.iterations = iterations;
    spec.gain = gain;
    SessionPlayer player(*session_, session_->ticket());
    Campaign c(*rig_, player);
    CampaignOutcome out = c.run(spec);
    print(label, out);
    return out;
  }

  /// Worst channel's relative RMSE at control iteration k (in the control band, or raw).
  static double worst(const CampaignOutcome& o, std::size_t k, bool broadband = false) {
    const auto& e = o.summary.iterations.at(k);
    const auto& v = broadband ? e.rmse_rel_broadband : e.rmse_rel;
    return *std::max_element(v.begin(), v.end());
  }
  /// Issue 6's figures for an adaptive campaign of 15 iterations on a badly wrong FRF.
  static void expect_large_error_figures(const CampaignOutcome& adaptive) {
    const auto& a = adaptive.summary.iterations;
    ASSERT_EQ(a.size(), 16u) << adaptive.reason;
    EXPECT_LE(worst(adaptive, 5), 0.15);   // the paper
    EXPECT_LE(worst(adaptive, 15), 0.10);  // the paper
    EXPECT_LE(worst(adaptive, 5), 0.10);   // beyond the paper
    EXPECT_LE(worst(adaptive, 10), 0.05);  // beyond the paper
    for (std::size_t k = 1; k < a.size(); ++k) {
      EXPECT_LE(worst(adaptive, k), 1.10 * worst(adaptive, k - 1)) << "iteration " << k;
    }
  }

  static void print(const std::string& label, const CampaignOutcome& o) {
    std::printf("%-28s result %-9s", label.c_str(), campaign_result_name(o.result));
    for (std::size_t k = 0; k < o.summary.iterations.size(); ++k) {
      std::printf(" k%zu:%.1f%%(%d)", k, 100 * worst(o, k), o.summary.iterations[k].table_runs);
    }
    const std::size_t last = o.summary.iterations.size() - 1;
    std::printf("  broadband at k%zu: %.1f%%\n", last, 100 * worst(o, last, true));
  }

  static inline fs::path dir_;
  static inline config::RigConfig* rig_ = nullptr;
  static inline control::Reference* reference_ = nullptr;
  static inline RigSession* session_ = nullptr;
};

TEST_F(ClosedLoop, AdaptiveWithAnAccurateFrfReaches5PercentIn2Iterations) {
  const auto o =
      campaign("adaptive-accurate", config::IterationMethod::Adaptive, 3, frf_path("sim.yaml"));
  ASSERT_GE(o.summary.iterations.size(), 3u) << o.reason;
  EXPECT_LE(worst(o, 2), 0.05);
  EXPECT_LE(worst(o, std::min<std::size_t>(3, o.summary.iterations.size() - 1)), 0.05);
}

TEST_F(ClosedLoop, SecantMeetsIssue15sGoalsOnTheSyntheticReference) {
  // <= 5 % within 3 table runs after D0's with the accurate FRF, within 7 with the bare
  // tables' (measured: 3.2 % at run 2; bare: 13.8 % at run 2, 2.9 % at run 3).
  const auto accurate =
      campaign("secant-accurate", config::IterationMethod::Secant, 3, frf_path("sim.yaml"));
  const auto bare =
      campaign("secant-bare", config::IterationMethod::Secant, 6, frf_path("sim-bare.yaml"));
  ASSERT_EQ(accurate.summary.iterations.size(), 4u) << accurate.reason;
  ASSERT_EQ(bare.summary.iterations.size(), 7u) << bare.reason;
  const auto to5 = table_runs_to(accurate.summary, 0.05);
  ASSERT_TRUE(to5.has_value());
  EXPECT_LE(*to5, 2);
  const auto bare_to5 = table_runs_to(bare.summary, 0.05);
  ASSERT_TRUE(bare_to5.has_value());
  EXPECT_LE(*bare_to5, 7);
}

TEST_F(ClosedLoop, TraditionalWithAnAccurateFrfIsSlower) {
  const auto slow = campaign("traditional-0.2", config::IterationMethod::Traditional, 5,
                             frf_path("sim.yaml"), 0.2);
  const auto fast = campaign("traditional-0.7", config::IterationMethod::Traditional, 5,
                             frf_path("sim.yaml"), 0.7);
  ASSERT_GE(slow.summary.iterations.size(), 3u);
  EXPECT_GT(worst(slow, 2), 0.05) << "alpha 0.2 should not yet be at 5 % after 2 iterations";
  EXPECT_LT(worst(fast, 5), worst(fast, 0));
}

TEST_F(ClosedLoop, BareTableFrfAdaptiveConvergesFarFasterThanTraditional) {
  // The paper's traditional alpha 0.1 does not converge on its large-error FRF. With the
  // bare-table FRF on this rig it does, slowly, and Eq. 13 says why: under the servo loop the
  // error matrix H_loaded J_bare keeps its eigenvalues within 61 degrees of the real axis
  // (worst at 12 Hz), so |1 - alpha lambda| < 1 on every line (docs/iteration.md,
  // "On the simulated rig (synthetic reference)"). Asserted is what holds: the prediction, the
  // measured convergence that agrees with it, the adaptive figures, and how much further they
  // get.
  const control::ModelError predicted = control::model_error(
      control::load_frf_csv(frf_path("sim.yaml")), control::load_frf_csv(frf_path("sim-bare.yaml")),
      {.alpha = 0.1, .band_hz = rig_->iteration.band_hz});
  std::printf("bare-table FRF model error: phase <= %.1f deg, radius <= %.3f\n",
              predicted.max_phase_deg.maxCoeff(), predicted.radius.maxCoeff());
  EXPECT_EQ(predicted.diverging_lines(), 0);
  EXPECT_EQ(predicted.uncorrected_lines(), 0);
  EXPECT_LT(predicted.max_phase_deg.maxCoeff(), 90.0);

  const auto trad = campaign("traditional-bare-0.1", config::IterationMethod::Traditional, 10,
                             frf_path("sim-bare.yaml"), 0.1);
  const auto& it = trad.summary.iterations;
  ASSERT_EQ(it.size(), 11u) << trad.reason;
  EXPECT_LT(worst(trad, 10), worst(trad, 1)) << "Eq. 13 predicts convergence here";

  const auto adaptive =
      campaign("adaptive-bare", config::IterationMethod::Adaptive, 15, frf_path("sim-bare.yaml"));
  expect_large_error_figures(adaptive);
  // After 5 adaptive iterations (11 table runs) the error is a third of traditional's after 10.
  EXPECT_LT(3.0 * worst(adaptive, 5), worst(trad, 10));
}

TEST_F(ClosedLoop, FrfPerturbedBy180DegreesTraditionalDivergesAdaptiveConverges) {
  control::FrfPerturbation p;
  p.phase_deg = 180;
  p.band_hz = {5.0, 15.0};
  const auto perturbed = control::perturb_frf(control::load_frf_csv(frf_path("sim.yaml")), p);
  const std::string path = (dir_ / "perturbed.frf.csv").string();
  control::save_frf_csv(path, perturbed);
  const auto trad =
      campaign("traditional-perturbed-0.1", config::IterationMethod::Traditional, 10, path, 0.1);
  const auto& t = trad.summary.iterations;
  ASSERT_EQ(t.size(), 11u) << trad.reason;
  EXPECT_GE(worst(trad, 10), worst(trad, 1) * 0.999)
      << "traditional alpha 0.1 on a 180-degree FRF error must not converge";
  // Eq. 13 predicts the growth: on the rotated lines H J0 = -I, so the error grows by
  // |1 + alpha| = 1.1 per iteration, and those lines soon carry all of it.
  const control::ModelError predicted = control::model_error(
      control::load_frf_csv(frf_path("sim.yaml")), perturbed, {.alpha = 0.1, .band_hz = {0.1, 20}});
  EXPECT_GT(predicted.diverging_lines(), 0);
  EXPECT_NEAR(predicted.radius.maxCoeff(), 1.1, 1e-6);
  const double growth = worst(trad, 10) / worst(trad, 0);
  std::printf("traditional on the 180-degree error: grew %.2fx in 10 iterations, Eq. 13: %.2fx\n",
              growth, std::pow(1.1, 10));
  EXPECT_NEAR(growth, std::pow(1.1, 10), 0.1 * std::pow(1.1, 10));
  const auto adaptive = campaign("adaptive-perturbed", config::IterationMethod::Adaptive, 15, path);
  expect_large_error_figures(adaptive);
}

TEST_F(ClosedLoop, SecantUndoesThe180DegreeErrorWhosePhaseTurnsInsideItsBands) {
  // Regression (issue 15): secant diverged here (150, 300, 36, 45, 59, 111 % at runs 1-6).
  // At the perturbation's smooth edges (4-5 and 15-16 Hz) the phase of G = H J0 turns by 170
  // degrees inside one 1 Hz band, so no single G per band fits and the band's step grew those
  // lines' error 1.3-1.6 times per run (bench/secant_large_error). Lines whose own scalar
  // model explains their pairs better now step with it; since the first step's gains from
  // D0's run against rest and its band prior: 150, 14, 3.9, 1.4, 0.8 % at runs 1-5.
  control::FrfPerturbation p;
  p.phase_deg = 180;
  p.band_hz = {5.0, 15.0};
  const std::string path = (dir_ / "perturbed-secant.frf.csv").string();
  control::save_frf_csv(path, control::perturb_frf(control::load_frf_csv(frf_path("sim.yaml")), p));
  const auto o = campaign("secant-perturbed", config::IterationMethod::Secant, 6, path);
  ASSERT_EQ(o.summary.iterations.size(), 7u) << o.reason;
  EXPECT_TRUE(campaign_succeeded(o.result)) << o.reason;
  // D0's run against rest shows the turned gain (C0 = -R there), and the first step inverts
  // it: a tenth of D0's error after it, where a first step of E0 alone doubled it (300 %).
  EXPECT_LT(worst(o, 1), 0.15 * worst(o, 0));
  // The issue's large-error goal, <= 5 % within 7 table runs (here within 4: 3.9 % at run 3
  // with gcc, 5.1 % with the clang ASan build's noise realisation), and no run worse than the
  // last.
  EXPECT_LE(worst(o, 3), 0.05);
  EXPECT_EQ(o.summary.iterations[3].table_runs, 4);
  for (std::size_t k = 1; k < o.summary.iterations.size(); ++k) {
    EXPECT_LE(worst(o, k), 1.05 * worst(o, k - 1)) << "iteration " << k;
  }
}

}  // namespace
}  // namespace shake::daemon::campaign_closed_loop_test
