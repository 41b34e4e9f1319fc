#include "control/identify/frf_check.hpp"

#include <cmath>
#include <cstdio>

namespace shake::control {
namespace {

std::string list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return "[" + out + "]";
}

}  // namespace

std::vector<std::string> check_frf_against_rig(const Frf& frf, const config::RigConfig& rig) {
  std::vector<std::string> problems;
  std::vector<std::string> channels;
  for (const auto& c : rig.channels) channels.push_back(c.name);
  if (frf.outputs != channels) {
    problems.push_back("outputs " + list(frf.outputs) + " differ from the rig's channels " +
                       list(channels));
  }
  if (frf.inputs != channels) {
    problems.push_back("inputs " + list(frf.inputs) + " differ from the rig's channels " +
                       list(channels));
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

}  // namespace shake::control
