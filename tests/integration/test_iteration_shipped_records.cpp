// Issue 15's table-run goals on every shipped record at full length (data/ground_motions, six
// channels: tests/support/shipped_record_reference.hpp), the secant method on the loaded
// simulated rig through the real servo thread in virtual time: with the FRF identified on that
// rig, with the same FRF turned by 180 degrees over 5-15 Hz (the paper's large error), and with
// the FRF of the bare tables.
// bench/record_campaigns.sh measures the same campaigns through the daemon, beside the
// traditional gains and the paper's method (docs/iteration.md, "Every shipped record").
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>

#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_perturb.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"
#include "support/identified_frf.hpp"
#include "support/shipped_record_reference.hpp"

namespace shake::daemon::iteration_shipped_records_test {
namespace {

namespace fs = std::filesystem;

// The issue's goals: <= 5 % within D0's run and three more with the accurate FRF, within 7
// runs with the large error or the bare tables' FRF.
constexpr int kLargeErrorRunsTo5 = 7;

struct RecordGoal {
  const char* record;
  int accurate_runs_to_5;  ///< the issue's goal is 4
  /// The servo's friction feed-forward (on in sim.yaml) turned off.
  bool without_friction_compensation = false;
};

// Named in CTest's listing and logs, not printed as 16 bytes of memory.
void PrintTo(const RecordGoal& g, std::ostream* os) {
  *os << g.record << ", accurate FRF by run " << g.accurate_runs_to_5
      << (g.without_friction_compensation ? ", without friction compensation" : "");
}

class ShippedRecord : public ::testing::TestWithParam<RecordGoal> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("shake-shipped-" + std::string(GetParam().record) + "-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    rig_ = test::shipped_rig("sim.yaml");
    if (GetParam().without_friction_compensation) rig_.servo.friction_compensation.coulomb_n = 0;
    const control::Frf frf = test::identified_frf(rig_);
    control::save_frf_csv(frf_path("accurate"), frf);
    control::FrfPerturbation p;
    p.phase_deg = 180;
    p.band_hz = {5.0, 15.0};
    control::save_frf_csv(frf_path("perturbed"), control::perturb_frf(frf, p));
    // The bare tables' FRF (sim-bare.yaml), used with the specimen on.
    auto bare_rig = test::shipped_rig("sim-bare.yaml");
    bare_rig.servo.friction_compensation = rig_.servo.friction_compensation;
    control::save_frf_csv(frf_path("bare"), test::identified_frf(bare_rig));
    session_ = std::make_unique<RigSession>(rig_, true);
    ASSERT_TRUE(session_->start().ok());
    ASSERT_EQ(session_->hydraulics_on(session_->ticket()).result, HydraulicsOn::Result::Reached);
  }
  void TearDown() override {
    session_.reset();
    fs::remove_all(dir_);
  }
  std::string frf_path(const std::string& name) const {
    return (dir_ / (name + ".frf.csv")).string();
  }

  /// Table runs until the worst channel is at or below 5 % (0 if never).
  int secant_runs_to_5(const std::string& frf, int iterations) {
    CampaignSpec spec;
    spec.out_dir = (dir_ / frf).string();
    spec.reference = test::shipped_record_reference(rig_, test::shipped_record(GetParam().record));
    spec.reference_source = GetParam().record;
    spec.frf_path = frf_path(frf);
    spec.method = config::IterationMethod::Secant;
    spec.iterations = iterations;
    SessionPlayer player(*session_, session_->ticket());
    Campaign c(rig_, player);
    const CampaignOutcome out = c.run(spec);
    std::printf("%-10s%s %-9s %-9s", GetParam().record,
                GetParam().without_friction_compensation ? " (no friction compensation)" : "",
                frf.c_str(), campaign_result_name(out.result));
    for (const auto& e : out.summary.iterations) {
      std::printf(" %.1f%%(%d)", 100 * e.worst_rmse_rel(), e.table_runs);
    }
    std::printf("\n");
    EXPECT_TRUE(campaign_succeeded(out.result)) << out.reason;
    EXPECT_EQ(out.summary.iterations.size(), static_cast<std::size_t>(iterations + 1));
    return table_runs_to(out.summary, 0.05).value_or(0);
  }

  fs::path dir_;
  config::RigConfig rig_;
  std::unique_ptr<RigSession> session_;
};

TEST_P(ShippedRecord, SecantReachesFivePercentWithinTheIssuesTableRuns) {
  const int accurate = secant_runs_to_5("accurate", GetParam().accurate_runs_to_5 - 1);
  EXPECT_GE(accurate, 1);
  EXPECT_LE(accurate, GetParam().accurate_runs_to_5);
  const int perturbed = secant_runs_to_5("perturbed", kLargeErrorRunsTo5 - 1);
  EXPECT_GE(perturbed, 1);
  EXPECT_LE(perturbed, kLargeErrorRunsTo5);
  const int bare = secant_runs_to_5("bare", kLargeErrorRunsTo5 - 1);
  EXPECT_GE(bare, 1);
  EXPECT_LE(bare, kLargeErrorRunsTo5);
}

// Measured at run 4, accurate FRF: 4.4 / 2.9 / 4.2 / 4.7 %; at run 7, 180 degrees: 3.3 / 1.8 /
// 3.6 / 3.0 % (El Centro, Loma Prieta, Kobe, Northridge; gcc -O2). Northridge's 3-run goal is
// not met robustly without the servo's friction feed-forward: 4.7 % at run 4 here, 5.0 %
// through the daemon, 5.4 % in the clang ASan build. Its Z, one horizontal component at 0.3,
// is where the vertical actuators' Coulomb friction weighs most (docs/iteration.md, "The
// vertical floor, diagnosed"); that case is asserted as it stands, by run 5 (3.4-3.7 %), so
// that it cannot get worse unseen.
INSTANTIATE_TEST_SUITE_P(Every, ShippedRecord,
                         ::testing::Values(RecordGoal{"elcentro", 4}, RecordGoal{"lomaprieta", 4},
                                           RecordGoal{"kobe", 4}, RecordGoal{"northridge", 4},
                                           RecordGoal{"northridge", 5, true}),
                         [](const auto& case_info) {
                           return std::string(case_info.param.record) +
                                  (case_info.param.without_friction_compensation
                                       ? "_without_friction_compensation"
                                       : "");
                         });

}  // namespace
}  // namespace shake::daemon::iteration_shipped_records_test
