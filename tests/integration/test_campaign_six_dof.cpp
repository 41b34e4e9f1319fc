// Every degree of freedom of both tables iterated (config/sim-6dof.yaml, twelve channels): the
// rotations' channels in rad/s^2 next to the translations' in g, identified and iterated
// jointly through the real servo thread in virtual time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"

namespace shake::daemon::campaign_six_dof_test {
namespace {

namespace fs = std::filesystem;

/// The synthetic earthquake's translations on the rig's twelve channels, its rotations quiet.
control::Reference translations_with_quiet_rotations(const config::RigConfig& rig) {
  const control::Reference three = control::synthetic_earthquake({}, 1);
  control::Reference ref;
  ref.fs_hz = three.fs_hz;
  ref.channels = config::channel_names(rig);
  ref.g =
      control::TimeSignals::Zero(three.g.rows(), static_cast<Eigen::Index>(rig.channels.size()));
  for (std::size_t c = 0; c < ref.channels.size(); ++c) {
    const auto from = std::find(three.channels.begin(), three.channels.end(), ref.channels[c]);
    if (from != three.channels.end()) {
      ref.g.col(static_cast<Eigen::Index>(c)) = three.g.col(from - three.channels.begin());
    }
  }
  return ref;
}

// Measured (clang -O2, this tree): the adaptive method takes the worst translation from 18.5 %
// (D0's run) to 11.3, 10.0, 8.4 and 8.2 % by run 9, and the worst quiet rotation's error from
// 0.19 to 0.041 rad/s^2 (95 to 21 times its noise floor). Issue 27's goal, 5 % within four runs
// after D0's, is not met: table 2's yaw is identified with a multiple coherence under 0.8 on 37
// of the band's 81 lines (0.16 at 17.3 Hz, at the specimen's mode), at 120 s and at 240 s of
// excitation and with no actuator friction, and the secant method and traditional alpha 0.5
// (steps of the whole inverse) make the rotations grow tenfold at 17 Hz in their first step
// and stop as `diverged` (docs/iteration.md, "Twelve channels").
TEST(CampaignSixDof, TwelveChannelsConvergeWithTheAdaptiveMethodAndTheQuietRotationsFall) {
  const auto rig = test::shipped_rig("sim-6dof.yaml");
  ASSERT_EQ(rig.channels.size(), 12u);
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  SessionPlayer player(session, session.ticket());
  const fs::path out = fs::temp_directory_path() / ("shake-six-dof-" + std::to_string(getpid()));
  fs::remove_all(out);

  CampaignSpec spec;
  spec.out_dir = out.string();
  spec.reference = translations_with_quiet_rotations(rig);
  spec.reference_source = "synthetic seed 1, rotations quiet";
  spec.method = config::IterationMethod::Adaptive;
  spec.iterations = 4;
  Campaign campaign(rig, player);
  const CampaignOutcome o = campaign.run(spec);
  const auto trip = session.status().fault_record.trip;
  ASSERT_TRUE(campaign_succeeded(o.result))
      << campaign_result_name(o.result) << ": " << o.reason << " (" << fault_name(trip.code)
      << " table " << int{trip.table} << " dof " << int{trip.dof} << " actuator " << trip.actuator
      << ": " << trip.value << " against " << trip.limit << ")";

  std::ifstream in(out / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["channels"], nlohmann::json(config::channel_names(rig)));
  ASSERT_EQ(s["channel_units"].size(), 12u);
  const auto& noise = s["noise_floor"];
  ASSERT_EQ(noise.size(), 12u);
  const auto& it = s["iterations"];
  ASSERT_EQ(it.size(), 5u);
  std::vector<double> worst, rotation;  // per control run
  std::printf(
      "twelve channels, adaptive: worst translation's relative RMSE, and the worst "
      "rotation's RMS error (rad/s^2) over its noise floor\n");
  for (const auto& e : it) {
    double w = 0, r = 0, floor = 0;
    for (std::size_t c = 0; c < 12; ++c) {
      const bool rot = config::is_rotation(rig.channels[c].dof);
      EXPECT_EQ(s["channel_units"][c], rot ? "rad/s^2" : "g");
      if (rot) {
        const double abs = e["rmse_abs_g"][c].get<double>();
        if (abs > r) r = abs, floor = noise[c]["noise_rms_g"].get<double>();
      } else {
        w = std::max(w, e["rmse_rel"][c].get<double>());
      }
    }
    worst.push_back(w);
    rotation.push_back(r);
    std::printf("  run %d: %.1f %%, %.4f rad/s^2 (%.0f x its floor)\n", e["table_runs"].get<int>(),
                100 * w, r, r / floor);
  }
  for (std::size_t k = 1; k < worst.size(); ++k) {
    EXPECT_LE(worst[k], worst[k - 1] * 1.02) << "control run " << k << " got worse";
  }
  EXPECT_LT(worst.back(), 0.10);
  EXPECT_LT(worst.back(), 0.5 * worst.front());
  EXPECT_LT(rotation.back(), 0.4 * rotation.front()) << "the quiet rotations are controlled";
  // Every rotation's noise floor is measured in its own unit: rad/s^2, not g.
  for (std::size_t c = 0; c < 12; ++c) {
    const double floor = noise[c]["noise_rms_g"].get<double>();
    if (config::is_rotation(rig.channels[c].dof)) {
      EXPECT_GT(floor, 5e-4) << rig.channels[c].name;
    } else {
      EXPECT_LT(floor, 5e-4) << rig.channels[c].name;
    }
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace shake::daemon::campaign_six_dof_test
