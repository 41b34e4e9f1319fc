#include "control/identify/frf_check.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "config/diagnostic.hpp"

namespace shake::control {
namespace {

/// "lines 3-9 (0.24-0.98 Hz), line 12 (1.5 Hz)": runs of FRF line indices, at most `max_runs`.
std::string describe_lines(const std::vector<Eigen::Index>& lines, const Eigen::VectorXd& f_hz) {
  constexpr std::size_t kMaxRuns = 4;
  std::string out;
  std::size_t runs = 0, i = 0;
  char text[120];
  while (i < lines.size()) {
    std::size_t j = i;
    while (j + 1 < lines.size() && lines[j + 1] == lines[j] + 1) ++j;
    if (runs == kMaxRuns) {
      std::snprintf(text, sizeof text, " and %zu more", lines.size() - i);
      return out + text;
    }
    if (i == j) {
      std::snprintf(text, sizeof text, "%sline %td (%g Hz)", out.empty() ? "" : ", ", lines[i],
                    f_hz[lines[i]]);
    } else {
      std::snprintf(text, sizeof text, "%slines %td-%td (%g-%g Hz)", out.empty() ? "" : ", ",
                    lines[i], lines[j], f_hz[lines[i]], f_hz[lines[j]]);
    }
    out += text;
    ++runs;
    i = j + 1;
  }
  return out;
}

}  // namespace

std::optional<std::string> degenerate_lines(const Frf& frf, std::array<double, 2> band_hz,
                                            double rcond) {
  std::vector<Eigen::Index> bad;
  for (Eigen::Index k = 0; k < frf.f_hz.size(); ++k) {
    if (frf.f_hz[k] < band_hz[0] || frf.f_hz[k] > band_hz[1]) continue;
    const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(frf.h[k]).singularValues();
    // The regularised inverse (impedance.hpp) keeps s_i >= rcond s_max: below that, a
    // direction of the drive would never be corrected; s_max = 0 is no response at all.
    if (s.size() == 0 || !s.allFinite() || !(s[0] > 0.0) || s[s.size() - 1] < rcond * s[0]) {
      bad.push_back(k);
    }
  }
  if (bad.empty()) return std::nullopt;
  char text[160];
  std::snprintf(text, sizeof text,
                "H is zero or cannot be inverted (smallest / largest singular value below rcond "
                "%g) in the control band %g-%g Hz on ",
                rcond, band_hz[0], band_hz[1]);
  return text + describe_lines(bad, frf.f_hz);
}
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
  if (frf.h.lines() == frf.f_hz.size()) {
    if (auto why = degenerate_lines(frf, band, rig.identification.rcond)) {
      problems.push_back(std::move(*why));
    }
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
