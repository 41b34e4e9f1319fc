// Issue 27's robustness campaigns: the simulated rig differs from what the controller was tuned
// and identified on (backend.sim.plant_scale: the plant's truth only; the servo, the limits and
// the iteration read the nominal file), the FRF is identified on the nominal rig, and the
// perturbed rig is iterated with the default method on the synthetic earthquake. Each reaches
// 5 % within 7 table runs, with no fault latched (no false trip of the safety monitor), but
// one: with valves 30 % slower than the datasheet the shipped x gains ring the loaded table
// (large-signal, as docs/servo.md's tuning step 3 warns), and the monitor trips on the table's
// real acceleration; the nominal gains hold valves 15 % slower. The figures of every case:
// docs/iteration.md, "When the rig is not the model".
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <ostream>

#include "control/identify/frf_csv.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "control/tuning/loop_stability.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/servo_response.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "plant_sim/plant_truth.hpp"
#include "support/identified_frf.hpp"
#include "support/shipped_rig.hpp"

namespace shake::daemon::perturbed_plant_test {
namespace {

namespace fs = std::filesystem;

constexpr int kTableRunsTo5 = 7;  // the issue's goal, D0's run included

struct Perturbation {
  const char* name;
  config::PlantScaleConfig scale;
  /// The nominal gains cannot hold this plant: its loop rings, and the monitor must trip.
  bool rings = false;
};

void PrintTo(const Perturbation& p, std::ostream* os) {
  *os << p.name;
}

config::PlantScaleConfig scaled(double config::PlantScaleConfig::*field, double factor) {
  config::PlantScaleConfig s;
  s.*field = factor;
  return s;
}

class PerturbedPlant : public ::testing::TestWithParam<Perturbation> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("shake-perturbed-" + std::string(GetParam().name) + "-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    nominal_ = test::shipped_rig("sim.yaml");
    control::save_frf_csv((dir_ / "nominal.frf.csv").string(), test::identified_frf(nominal_));
    rig_ = nominal_;
    rig_.backend.sim.plant_scale = GetParam().scale;
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  config::RigConfig nominal_;
  config::RigConfig rig_;
};

TEST_P(PerturbedPlant, TheDefaultMethodReachesFivePercentWithinSevenTableRunsWithNoTrip) {
  RigSession session(rig_, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  CampaignSpec spec;
  spec.out_dir = (dir_ / "campaign").string();
  spec.reference = control::synthetic_earthquake({}, 3);
  spec.reference_source = "synthetic seed 3";
  spec.frf_path = (dir_ / "nominal.frf.csv").string();
  spec.method = nominal_.iteration.method;  // the default
  spec.iterations = kTableRunsTo5 - 1;
  SessionPlayer player(session, session.ticket());
  // The campaign is the nominal rig's: the controller knows nothing of the plant's scale.
  Campaign campaign(nominal_, player);
  const CampaignOutcome out = campaign.run(spec);
  std::printf("%-28s %-9s", GetParam().name, campaign_result_name(out.result));
  for (const auto& e : out.summary.iterations) {
    std::printf(" %.1f%%(%d)", 100 * e.worst_rmse_rel(), e.table_runs);
  }
  std::printf("\n");
  // The small-signal loop of the plant as it is, with the nominal gains (what a tuner would
  // see, were the plant known).
  const auto loop = control::tuning::analyse_loop(
      plant::simulated_truth(rig_), control::servo::ServoGains::from_config(nominal_.servo), 10.0);
  const FaultRecord fault = session.status().fault_record;
  std::printf("  the plant's loop with the nominal gains: %s; fault: %s", loop.describe().c_str(),
              fault_name(fault.trip.code));
  if (fault.trip.code != FaultCode::None) {
    std::printf(" (%s, actuator %d, %.4g against %.4g at %.2f s)",
                control::safety::evidence_name(fault.trip.evidence), fault.trip.actuator,
                fault.trip.value, fault.trip.limit, fault.time_s);
  }
  std::printf("\n");
  using M = control::safety::Margins;
  const M& m = session.status().margins;
  std::printf(
      "  peak of statistic over threshold: flow %.2f, flow response %.2f, force fight %.2f, "
      "actuator pressure %.2f, kinematic %.2f\n",
      m.peak[M::Flow], m.peak[M::FlowResponse], m.peak[M::ForceFight], m.peak[M::ActuatorPressure],
      m.peak[M::Kinematic]);
  if (GetParam().rings) {
    // What rings is the loop, not the monitor: the x acceleration above 40 Hz against below,
    // for a 0.2 g multi-sine (0.07 on the nominal rig).
    const double ratio = high_frequency_ratio(rig_, 0.2)[0];
    std::printf("  x acceleration above 40 Hz over below: %.2f\n", ratio);
    EXPECT_GT(ratio, 1.0);
    EXPECT_EQ(out.result, CampaignResult::Fault);
    EXPECT_EQ(fault.trip.code, FaultCode::LimitAcceleration) << "the table's real acceleration";
    EXPECT_GT(std::abs(fault.trip.value), fault.trip.limit);
    return;
  }
  ASSERT_TRUE(campaign_succeeded(out.result)) << out.reason;
  const std::optional<int> runs = table_runs_to(out.summary, 0.05);
  ASSERT_TRUE(runs.has_value()) << "never at 5 %";
  EXPECT_LE(*runs, kTableRunsTo5);
  EXPECT_EQ(session.status().fault, FaultCode::None) << "a trip on a rig that is only different";
}

INSTANTIATE_TEST_SUITE_P(
    Issue27, PerturbedPlant,
    ::testing::Values(
        Perturbation{"friction_minus_50", scaled(&config::PlantScaleConfig::friction, 0.5)},
        Perturbation{"friction_plus_50", scaled(&config::PlantScaleConfig::friction, 1.5)},
        Perturbation{"bulk_modulus_minus_30", scaled(&config::PlantScaleConfig::bulk_modulus, 0.7)},
        Perturbation{"specimen_mass_plus_20",
                     scaled(&config::PlantScaleConfig::specimen_mass, 1.2)},
        Perturbation{"valve_bandwidth_minus_15",
                     scaled(&config::PlantScaleConfig::valve_bandwidth, 0.85)},
        Perturbation{"valve_bandwidth_minus_30",
                     scaled(&config::PlantScaleConfig::valve_bandwidth, 0.7), true},
        Perturbation{"accelerometer_gain_plus_5",
                     scaled(&config::PlantScaleConfig::accelerometer_gain, 1.05)}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace shake::daemon::perturbed_plant_test
