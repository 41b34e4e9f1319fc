// Four tables under one flexible deck, every DOF iterated (config/sim-array4.yaml, 24
// channels): a campaign identified on the rig, then iterated by the adaptive method and by the
// secant method (the default) with the same FRF, through the real servo thread in virtual time,
// on the synthetic earthquake at 0.25 g (tables 3 and 4 move as 1 and 2, the rotations quiet).
// Prints the worst channel's relative RMSE per table run, the identification's coherence per
// output, and the wall time (docs/iteration.md, "Four tables").
//   build/bench/array_campaign [iterations]
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "config/load.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/jobs/campaign.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"

namespace {

using namespace shake;
namespace fs = std::filesystem;

control::Reference reference_for(const config::RigConfig& rig) {
  control::SyntheticSpec quake;
  quake.peak_g =
      0.25;  // 0.4 g trips limit_pressure on table 2, whose fixed bearings carry the deck
  const control::Reference three = control::synthetic_earthquake(quake, 1);
  control::Reference ref;
  ref.fs_hz = three.fs_hz;
  ref.channels = config::channel_names(rig);
  ref.g =
      control::TimeSignals::Zero(three.g.rows(), static_cast<Eigen::Index>(ref.channels.size()));
  for (std::size_t c = 0; c < ref.channels.size(); ++c) {
    std::string name = ref.channels[c];
    if (name.back() == '3') name.back() = '1';
    if (name.back() == '4') name.back() = '2';
    const auto from = std::find(three.channels.begin(), three.channels.end(), name);
    if (from != three.channels.end()) {
      ref.g.col(static_cast<Eigen::Index>(c)) = three.g.col(from - three.channels.begin());
    }
  }
  return ref;
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 6;
  const auto rig =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim-array4.yaml");
  daemon::RigSession session(rig, true);
  if (!session.start().ok() ||
      session.hydraulics_on(session.ticket()).result != daemon::HydraulicsOn::Result::Reached) {
    std::fprintf(stderr, "the rig did not start\n");
    return 1;
  }
  daemon::SessionPlayer player(session, session.ticket());
  const fs::path dir = fs::temp_directory_path() / ("shake-array4-" + std::to_string(getpid()));
  fs::remove_all(dir);
  int status = 0;
  for (const auto method : {config::IterationMethod::Adaptive, config::IterationMethod::Secant}) {
    daemon::CampaignSpec spec;
    spec.out_dir = (dir / config::iteration_method_name(method)).string();
    spec.reference = reference_for(rig);
    spec.reference_source = "synthetic seed 1 at 0.25 g";
    spec.method = method;
    spec.iterations = iterations;
    if (method == config::IterationMethod::Secant)
      spec.frf_path = (dir / "adaptive" / "frf.csv").string();
    const auto t0 = std::chrono::steady_clock::now();
    daemon::Campaign campaign(rig, player);
    daemon::CampaignOutcome o;
    try {
      o = campaign.run(spec);
    } catch (const std::exception& e) {
      std::printf("%-8s refused: %s\n", config::iteration_method_name(method), e.what());
      continue;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-8s %-9s %5.1f s wall:", config::iteration_method_name(method),
                daemon::campaign_result_name(o.result), wall);
    for (const auto& e : o.summary.iterations) {
      std::printf(" %.1f%%(%d)", 100 * e.worst_rmse_rel(), e.table_runs);
    }
    std::printf("%s%s\n", o.reason.empty() ? "" : "  ", o.reason.c_str());
    if (method == config::IterationMethod::Adaptive) {
      const control::Frf frf = control::load_frf_csv((dir / "adaptive" / "frf.csv").string());
      std::printf("identified coherence, lines of the 0.1-20 Hz band under 0.8 per output:");
      for (Eigen::Index o2 = 0; o2 < frf.coherence.rows(); ++o2) {
        int low = 0, band = 0;
        for (Eigen::Index l = 0; l < frf.coherence.cols(); ++l) {
          if (frf.f_hz[l] < 0.1 || frf.f_hz[l] > 20.0) continue;
          ++band;
          low += frf.coherence(o2, l) < 0.8;
        }
        std::printf(" %s %d/%d", frf.outputs[static_cast<std::size_t>(o2)].c_str(), low, band);
      }
      std::printf("\n");
    }
    if (session.status().fault != daemon::FaultCode::None) {
      std::printf("fault: %s\n", daemon::fault_name(session.status().fault));
      status = 1;
      break;
    }
  }
  fs::remove_all(dir);
  return status;
}
