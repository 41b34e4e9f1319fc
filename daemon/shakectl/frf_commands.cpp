// `shakectl frf ...`: offline operations on FRF files.
#include <cstdio>
#include <exception>

#include "config/diagnostic.hpp"
#include "config/load.hpp"
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_perturb.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"

namespace shake::daemon::shakectl {
namespace {

constexpr const char* kUsage =
    "usage: shakectl frf <verb> ...\n"
    "  perturb IN OUT --phase-deg P --band LO:HI [--gain-db G] [--edge-hz E]\n"
    "      rotate the phase of every element by P degrees over the band (raised-cosine\n"
    "      edges of E Hz, default 10 % of the band) and scale the magnitude by G dB\n"
    "  check FILE --config RIG.yaml\n"
    "      say whether an FRF (channels, fs, band) fits a rig\n";

int perturb(const std::vector<std::string>& args) {
  const Arguments a(args, {"phase-deg", "band", "gain-db", "edge-hz"}, {});
  if (a.positionals().size() != 2) throw UsageError("frf perturb needs IN and OUT");
  const auto phase = a.number("phase-deg");
  const auto band = a.band("band");
  if (!phase || !band) throw UsageError("frf perturb needs --phase-deg and --band");
  control::FrfPerturbation p;
  p.phase_deg = *phase;
  p.band_hz = *band;
  p.gain_db = a.number("gain-db").value_or(0.0);
  p.edge_hz = a.number("edge-hz").value_or(-1.0);
  const control::Frf in = control::load_frf_csv(a.positionals()[0]);
  control::save_frf_csv(a.positionals()[1], control::perturb_frf(in, p));
  std::printf("%s: phase rotated by %g deg and magnitude scaled by %g dB over %g-%g Hz -> %s\n",
              a.positionals()[0].c_str(), p.phase_deg, p.gain_db, p.band_hz[0], p.band_hz[1],
              a.positionals()[1].c_str());
  return kExitOk;
}

int check(const std::vector<std::string>& args) {
  const Arguments a(args, {"config"}, {});
  if (a.positionals().size() != 1 || !a.value("config")) {
    throw UsageError("frf check needs FILE and --config RIG.yaml");
  }
  const auto rig = config::load_rig_config_or_throw(*a.value("config"));
  const control::Frf frf = control::load_frf_csv(a.positionals()[0]);
  const auto problems = control::check_frf_against_rig(frf, rig);
  for (const auto& p : problems) std::printf("%s: %s\n", a.positionals()[0].c_str(), p.c_str());
  if (problems.empty())
    std::printf("%s: fits the rig '%s'\n", a.positionals()[0].c_str(), rig.name.c_str());
  return problems.empty() ? kExitOk : kExitFailure;
}

int run(const std::vector<std::string>& args) {
  return dispatch_verbs("frf", kUsage, {{"perturb", &perturb}, {"check", &check}}, args);
}

}  // namespace

const CommandGroup& frf_group() {
  static const CommandGroup group{"frf", "FRF files: perturb, check (offline)", kUsage, &run};
  return group;
}

}  // namespace shake::daemon::shakectl
