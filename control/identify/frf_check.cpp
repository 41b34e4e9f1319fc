#include "control/identify/frf_check.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "config/diagnostic.hpp"

namespace shake::control {
std::vector<std::string> check_frf_against_rig(const Frf& frf, const config::RigConfig& rig) {
  std::vector<std::string> problems;
  std::vector<std::string> channels;
  for (const auto& c : rig.channels) channels.push_back(c.name);
  if (frf.outputs != channels) {
    problems.push_back("outputs " + config::name_list(frf.outputs) +
                       " differ from the rig's channels " + config::name_list(channels));
  }
  if (frf.inputs != channels) {
    problems.push_back("inputs " + config::name_list(frf.inputs) +
                       " differ from the rig's channels " + config::name_list(channels));
  }
  char text[200];
  if (std::abs(frf.fs_hz - rig.fs_hz) > 1e-9 * rig.fs_hz) {
    std::snprintf(text, sizeof text, "fs_hz is %g, the rig runs at %g", frf.fs_hz, rig.fs_hz);
    problems.emplace_back(text);
  }
  const auto& band = rig.iteration.band_hz;
  if (frf.f_hz.size() == 0 || frf.f_hz[frf.f_hz.size() - 1] < band[1] || frf.f_hz[0] > band[0]) {
    std::snprintf(text, sizeof text,
                  "the FRF's lines (%g-%g Hz) do not cover the iteration band %g-%g Hz",
                  frf.f_hz.size() ? frf.f_hz[0] : 0.0,
                  frf.f_hz.size() ? frf.f_hz[frf.f_hz.size() - 1] : 0.0, band[0], band[1]);
    problems.emplace_back(text);
  }
  return problems;
}

void require_frf_fits_rig(const Frf& frf, const config::RigConfig& rig, const std::string& name) {
  const auto problems = check_frf_against_rig(frf, rig);
  if (problems.empty()) return;
  std::string all;
  for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
  throw std::runtime_error(name + ": FRF does not fit the rig: " + all);
}

}  // namespace shake::control
