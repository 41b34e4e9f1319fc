// Zero false trips: long runs of normal operation on both shipped rigs through the real servo
// thread and its safety monitor, with the shipped defaults. Hydraulics on (low, dwell, high),
// the identification (noise run and 120 s of random excitation), campaigns on two shipped
// records scaled to 90 % of the rig's limits, a stop fade and an abort mid-drive, hydraulics
// off and on again: nothing latches, nothing warns, and every test keeps its margin.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "control/identify/frf_csv.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "safety_support.hpp"

namespace shake::daemon::safety_normal_operation_test {
namespace {

namespace fs = std::filesystem;

void expect_quiet(const RigSession& session, const config::RigConfig& rig, const char* after) {
  const StationStatus s = session.status();
  EXPECT_EQ(s.fault, FaultCode::None)
      << "after " << after << ": " << test::describe(rig, s.fault_record);
  EXPECT_EQ(s.warnings, 0u) << "after " << after << ": " << test::describe(rig, s.last_warning);
}

/// Plays `drive` and calls `action` once the run has played `at` samples.
RunOutcome play_and(RigSession& session, PlayRun& run, std::int64_t at,
                    const std::function<void()>& action) {
  std::thread trigger([&] {
    while (run.progress.load() < at && !run.finished())
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    action();
  });
  const RunOutcome o = session.play(run);
  trigger.join();
  return o;
}

void normal_operation(const char* config_name) {
  const auto rig = test::shipped_rig(config_name);
  const fs::path dir = fs::temp_directory_path() / ("shake-safety-" + std::string(config_name) +
                                                    "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  RigSession session(rig, /*virtual_time=*/true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  expect_quiet(session, rig, "hydraulics on");
  EXPECT_EQ(session.status().supply_stage, SupplyStage::High);

  SessionPlayer player(session, session.ticket());
  const IdentifyResult id = identify_rig(rig, player, {});
  ASSERT_EQ(id.outcome, RunOutcome::Completed);
  expect_quiet(session, rig, "identification");
  const std::string frf = (dir / "frf.csv").string();
  control::save_frf_csv(frf, id.frf);

  int k = 0;
  for (const auto* record : {&test::kElCentro, &test::kLomaPrieta}) {
    CampaignSpec spec;
    spec.out_dir = (dir / ("c" + std::to_string(k++))).string();
    spec.reference = test::shipped_earthquake(rig, *record, 0.9);
    spec.reference_source = (*record)[0];
    spec.frf_path = frf;
    spec.method = config::IterationMethod::Adaptive;
    spec.iterations = 2;
    Campaign campaign(rig, player);
    const CampaignOutcome o = campaign.run(spec);
    EXPECT_TRUE(campaign_succeeded(o.result))
        << (*record)[0] << ": " << campaign_result_name(o.result) << " " << o.reason;
    expect_quiet(session, rig, (*record)[0].c_str());
  }

  // A stop and an abort in the middle of the strongest motion of the El Centro reference.
  const auto reference = test::shipped_earthquake(rig, test::kElCentro, 0.9);
  const Eigen::MatrixXd drive = test::displacement_drive(reference, rig.gravity_mps2);
  Eigen::Index strongest = 0;
  reference.g.cwiseAbs().rowwise().maxCoeff().maxCoeff(&strongest);
  PlayRun stopped(100, RunKind::Play, drive, rig, session.ticket());
  EXPECT_EQ(play_and(session, stopped, strongest, [&] { session.request_stop(); }),
            RunOutcome::Stopped);
  expect_quiet(session, rig, "a stop mid-drive");
  PlayRun aborted(101, RunKind::Play, drive, rig, session.ticket());
  EXPECT_EQ(play_and(session, aborted, strongest, [&] { session.request_abort(); }),
            RunOutcome::Aborted);
  session.hydraulics_off();
  expect_quiet(session, rig, "an abort mid-drive and hydraulics off");
  EXPECT_EQ(session.status().supply_stage, SupplyStage::Off);
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  session.hydraulics_off();
  expect_quiet(session, rig, "hydraulics on and off again");

  const auto margins = session.status().margins;
  test::print_margins(config_name, margins);
  using M = control::safety::Margins;
  for (int i = 0; i < M::kCount; ++i) {
    const auto of = static_cast<M::Of>(i);
    // The plausibility tests judge the sensors, not the motion: whatever the drive, normal
    // operation stays far from them. The motion limits sit just above the pre-run limits
    // (a drive at 90 % of them reaches 82 % of a runtime limit 1.1 times higher).
    const bool plausibility = of == M::LvdtParity || of == M::AccelParity || of == M::Kinematic ||
                              of == M::Flow || of == M::ForceFight || of == M::Supply;
    EXPECT_LT(margins.peak[of], plausibility ? 0.5 : 0.9)
        << M::name(of) << " on " << config_name << ": too close to tripping in normal operation";
  }
  fs::remove_all(dir);
}

TEST(SafetyNormalOperation, LoadedRigNeverTrips) {
  normal_operation("sim.yaml");
}
TEST(SafetyNormalOperation, BareTablesNeverTrip) {
  normal_operation("sim-bare.yaml");
}

}  // namespace
}  // namespace shake::daemon::safety_normal_operation_test
