// The closed loop through the emulated boards: `hydraulics on`, identification and a
// two-iteration adaptive campaign, the real servo thread in virtual time (the emulator's clock
// is the plant's tick), against the same campaign on config/sim.yaml. The boards add only
// their converters (16-bit ADCs and DACs, calibrated) and the channel map: the worst channel's
// RMSE agrees within 1 percentage point, with the inputs read by instructions (pacing:
// software) and from the board's hardware-timed scan (pacing: daq) alike.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "comedi_emulator/emulated_board.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "hal/comedi_emulation.hpp"

namespace shake::daemon::emulated_campaign_test {
namespace {

namespace fs = std::filesystem;

double worst(const CampaignOutcome& o, std::size_t k) {
  const auto& v = o.summary.iterations.at(k).rmse_rel;
  return *std::max_element(v.begin(), v.end());
}

CampaignOutcome run_campaign(const config::RigConfig& rig, const fs::path& out) {
  RigSession session(rig, true);
  EXPECT_TRUE(session.start().ok());
  EXPECT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  CampaignSpec spec;
  spec.out_dir = out.string();
  spec.reference = control::synthetic_earthquake({}, 1);
  spec.reference_source = "synthetic seed 1";
  spec.method = config::IterationMethod::Adaptive;
  spec.iterations = 2;
  SessionPlayer player(session, session.ticket());
  Campaign c(rig, player);
  CampaignOutcome o = c.run(spec);
  std::printf("%s:", rig.name.c_str());
  for (std::size_t k = 0; k < o.summary.iterations.size(); ++k) {
    std::printf(" k%zu %.2f%%", k, 100 * worst(o, k));
  }
  std::printf("\n");
  return o;
}

TEST(EmulatedCampaign, WorstChannelRmseWithinOnePointOfTheSimulatedRigWithEitherPacing) {
  test::Emu emu;
  emu.restart(true);
  ASSERT_TRUE(hal::comedi_boards_emulated());
  const fs::path dir =
      fs::temp_directory_path() / ("shake-emu-campaign-" + std::to_string(getpid()));
  const auto sim =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  const auto emulated = test::emulated_rig();
  const CampaignOutcome a = run_campaign(sim, dir / "sim");
  const CampaignOutcome b = run_campaign(emulated, dir / "emulated");
  EXPECT_GT(emu.tick(), 100000) << "the emulated plant ran the campaign";
  emu.restart(true);  // a fresh plant behind the boards
  auto daq = emulated;
  daq.backend.comedi.pacing = config::ComediPacing::Daq;
  daq.name += ", pacing: daq";
  const CampaignOutcome c = run_campaign(daq, dir / "daq");
  EXPECT_GT(emu.count("/dev/comedi2", 4), 100000u) << "the campaign read the board's scans";
  ASSERT_EQ(a.summary.iterations.size(), 3u) << a.reason;
  ASSERT_EQ(b.summary.iterations.size(), 3u) << b.reason;
  ASSERT_EQ(c.summary.iterations.size(), 3u) << c.reason;
  EXPECT_NEAR(worst(b, 2), worst(a, 2), 0.01);
  EXPECT_NEAR(worst(b, 1), worst(a, 1), 0.01);
  EXPECT_NEAR(worst(c, 2), worst(b, 2), 0.01) << "daq against software pacing";
  EXPECT_NEAR(worst(c, 1), worst(b, 1), 0.01);
  EXPECT_NEAR(worst(c, 2), worst(a, 2), 0.01);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shake::daemon::emulated_campaign_test
