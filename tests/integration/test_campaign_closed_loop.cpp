// NOT BUILT YET (pending/ is outside the test globs), kept so that the next session starts
// from it. These are issue 6's closed-loop acceptance tests; they fail today, for a reason in
// the rig's physics, not in the iteration: the shipped specimen's bearings (2.5e7 N/m per
// bearing in x and y, 1e8 N/m per table) are so stiff that any difference between the two
// tables' motion (the reference's 0.1 s wave-passage delay; the identification's uncorrelated
// excitation) needs more force than the two 25 MPa x 0.0075 m^2 actuators can give, so the
// tables cannot follow the drive (D0's RMSE: 290 %). With 2.5e6 N/m in x and y, D0 already
// lands on the reference (peaks 0.41 g for 0.40 g), but the loaded oil column then stays
// above the bare one, against issue 3's resonance tests. See the issue 6 note.
// Drive iteration closed around the simulated rig (issue 6's acceptance figures): the default
// synthetic reference (20 s, +-0.4 g, 0.1-20 Hz), the real servo thread in virtual time.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_perturb.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/session_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"

namespace shake::daemon {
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
      const auto rig = test::shipped_rig(name);
      RigSession session(rig, true);
      ASSERT_TRUE(session.start().ok());
      ASSERT_FALSE(session.hydraulics_on().has_value());
      SessionPlayer player(session);
      const IdentifyResult id = identify_rig(rig, player, {});
      ASSERT_EQ(id.outcome, RunOutcome::Completed);
      control::save_frf_csv(frf_path(name), id.frf);
    }
    session_ = new RigSession(*rig_, true);
    ASSERT_TRUE(session_->start().ok());
    ASSERT_FALSE(session_->hydraulics_on().has_value());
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
    SessionPlayer player(*session_);
    Campaign c(*rig_, player);
    CampaignOutcome out = c.run(spec);
    print(label, out);
    return out;
  }

  /// Worst channel's relative RMSE at control iteration k.
  static double worst(const CampaignOutcome& o, std::size_t k) {
    double w = 0;
    for (const auto& v : o.summary["iterations"][k]["rmse_rel"]) w = std::max(w, v.get<double>());
    return w;
  }
  static void print(const std::string& label, const CampaignOutcome& o) {
    std::printf("%-28s result %-9s", label.c_str(), o.result.c_str());
    for (std::size_t k = 0; k < o.summary["iterations"].size(); ++k) {
      std::printf(" k%zu:%.1f%%(%d)", k, 100 * worst(o, k),
                  o.summary["iterations"][k]["table_runs"].get<int>());
    }
    std::printf("\n");
  }

  static inline fs::path dir_;
  static inline config::RigConfig* rig_ = nullptr;
  static inline control::Reference* reference_ = nullptr;
  static inline RigSession* session_ = nullptr;
};

TEST_F(ClosedLoop, AdaptiveWithAnAccurateFrfReaches5PercentIn2Iterations) {
  const auto o =
      campaign("adaptive-accurate", config::IterationMethod::Adaptive, 3, frf_path("sim.yaml"));
  ASSERT_GE(o.summary["iterations"].size(), 3u) << o.reason;
  EXPECT_LE(worst(o, 2), 0.05);
  EXPECT_LE(worst(o, std::min<std::size_t>(3, o.summary["iterations"].size() - 1)), 0.05);
}

TEST_F(ClosedLoop, TraditionalWithAnAccurateFrfIsSlower) {
  const auto slow = campaign("traditional-0.2", config::IterationMethod::Traditional, 5,
                             frf_path("sim.yaml"), 0.2);
  const auto fast = campaign("traditional-0.7", config::IterationMethod::Traditional, 5,
                             frf_path("sim.yaml"), 0.7);
  ASSERT_GE(slow.summary["iterations"].size(), 3u);
  EXPECT_GT(worst(slow, 2), 0.05) << "alpha 0.2 should not yet be at 5 % after 2 iterations";
  EXPECT_LT(worst(fast, 5), worst(fast, 0));
}

TEST_F(ClosedLoop, BareTableFrfTraditionalDoesNotConvergeAdaptiveDoes) {
  const auto trad = campaign("traditional-bare-0.1", config::IterationMethod::Traditional, 10,
                             frf_path("sim-bare.yaml"), 0.1);
  const auto& it = trad.summary["iterations"];
  ASSERT_GE(it.size(), 2u);
  EXPECT_GE(worst(trad, it.size() - 1), worst(trad, 1) * 0.999)
      << "traditional alpha 0.1 on the bare-table FRF must not converge";

  const auto adaptive =
      campaign("adaptive-bare", config::IterationMethod::Adaptive, 15, frf_path("sim-bare.yaml"));
  const auto& a = adaptive.summary["iterations"];
  ASSERT_GE(a.size(), 6u) << adaptive.reason;
  EXPECT_LE(worst(adaptive, 5), 0.15);
  if (a.size() > 15) {
    EXPECT_LE(worst(adaptive, 15), 0.10);
  }
  for (std::size_t k = 1; k < a.size(); ++k) {
    EXPECT_LE(worst(adaptive, k), 1.10 * worst(adaptive, k - 1)) << "iteration " << k;
  }
}

TEST_F(ClosedLoop, FrfPerturbedBy180DegreesAdaptiveStillConverges) {
  control::FrfPerturbation p;
  p.phase_deg = 180;
  p.band_hz = {5.0, 15.0};
  const auto perturbed = control::perturb_frf(control::load_frf_csv(frf_path("sim.yaml")), p);
  const std::string path = (dir_ / "perturbed.frf.csv").string();
  control::save_frf_csv(path, perturbed);
  const auto trad =
      campaign("traditional-perturbed-0.1", config::IterationMethod::Traditional, 10, path, 0.1);
  const auto& t = trad.summary["iterations"];
  ASSERT_GE(t.size(), 2u);
  EXPECT_GE(worst(trad, t.size() - 1), worst(trad, 1) * 0.999);
  const auto adaptive = campaign("adaptive-perturbed", config::IterationMethod::Adaptive, 15, path);
  ASSERT_GE(adaptive.summary["iterations"].size(), 6u) << adaptive.reason;
  EXPECT_LE(worst(adaptive, 5), 0.15);
}

}  // namespace
}  // namespace shake::daemon
