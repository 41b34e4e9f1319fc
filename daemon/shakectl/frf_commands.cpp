// `shakectl frf ...`: offline operations on FRF files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>

#include "config/diagnostic.hpp"
#include "config/load.hpp"
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_model_error.hpp"
#include "control/identify/frf_perturb.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"

namespace shake::daemon::shakectl {
namespace frf_verbs {

constexpr const char* kUsage =
    "usage: shakectl frf <verb> ...\n"
    "  perturb IN OUT --phase-deg P --band LO:HI [--gain-db G] [--edge-hz E]\n"
    "      rotate the phase of every element by P degrees over the band (raised-cosine\n"
    "      edges of E Hz, default 10 % of the band) and scale the magnitude by G dB\n"
    "  check FILE --config RIG.yaml\n"
    "      say whether an FRF (channels, fs, band) fits a rig\n"
    "  compare ACTUAL MODEL [--gain A] [--band LO:HI] [--rcond R] [--config RIG.yaml]\n"
    "          [--rows-hz W] [--out LINES.csv]\n"
    "      the model FRF's error against the actual one (eigenvalues of H J0) and whether\n"
    "      traditional iteration with alpha A (default 0.1) converges on every line;\n"
    "      --config takes band and rcond from the rig's iteration and identification keys;\n"
    "      exit 0 converges on every line, 1 when a line diverges or is left uncorrected\n";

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

void write_lines(const std::string& path, const control::ModelError& m) {
  std::ofstream out(path);
  out << "f_hz,max_phase_deg,min_gain,max_gain,radius,norm\n";
  out.precision(10);
  for (Eigen::Index l = 0; l < m.f_hz.size(); ++l)
    out << m.f_hz[l] << ',' << m.max_phase_deg[l] << ',' << m.min_gain[l] << ',' << m.max_gain[l]
        << ',' << m.radius[l] << ',' << m.norm[l] << '\n';
  if (!out) throw config::InputError(config::Diagnostic{path, 0, 0, "", "cannot be written"});
}

// One row per `width` Hz of the band: worst phase, gain range, worst radius and norm.
void print_rows(const control::ModelError& m, double width) {
  std::printf("  %-13s %9s %13s %8s %8s\n", "band Hz", "phase deg", "|lambda|", "radius", "norm");
  Eigen::Index l = 0;
  while (l < m.f_hz.size()) {
    const double lo = m.f_hz[l];
    const double hi = (std::floor(lo / width) + 1.0) * width;
    double phase = 0, gmin = 1e300, gmax = 0, radius = 0, norm = 0;
    const Eigen::Index first = l;
    for (; l < m.f_hz.size() && m.f_hz[l] < hi; ++l) {
      phase = std::max(phase, m.max_phase_deg[l]);
      gmin = std::min(gmin, m.min_gain[l]);
      gmax = std::max(gmax, m.max_gain[l]);
      radius = std::max(radius, m.radius[l]);
      norm = std::max(norm, m.norm[l]);
    }
    char range[32];
    std::snprintf(range, sizeof range, "%.2f-%.2f", m.f_hz[first], m.f_hz[l - 1]);
    std::printf("  %-13s %9.1f %6.2f-%-6.2f %8.3f %8.3f%s\n", range, phase, gmin, gmax, radius,
                norm, radius > 1.0 + 1e-12 ? "  diverges" : "");
  }
}

int compare(const std::vector<std::string>& args) {
  const Arguments a(args, {"gain", "band", "rcond", "config", "rows-hz", "out"}, {});
  if (a.positionals().size() != 2) throw UsageError("frf compare needs ACTUAL and MODEL");
  const std::string& actual_path = a.positionals()[0];
  const std::string& model_path = a.positionals()[1];
  const control::Frf actual = control::load_frf_csv(actual_path);
  const control::Frf model = control::load_frf_csv(model_path);
  control::ModelErrorOptions o;
  o.band_hz = model.band_hz;
  if (const auto rig = a.value("config")) {
    const auto r = config::load_rig_config_or_throw(*rig);
    o.band_hz = r.iteration.band_hz;
    o.rcond = r.identification.rcond;
  }
  o.alpha = a.number("gain").value_or(0.1);
  if (const auto band = a.band("band")) o.band_hz = *band;
  if (const auto rcond = a.number("rcond")) o.rcond = *rcond;
  const double width = a.number("rows-hz").value_or(1.0);
  // A row narrower than the lines' own spacing in floating point never advances (a hang).
  if (!(o.alpha > 0.0) || !(o.rcond >= 0.0 && o.rcond < 1.0) || !(width >= 1e-3 && width <= 1e6))
    throw UsageError(
        "frf compare needs --gain > 0, 0 <= --rcond < 1 and --rows-hz in [0.001, 1e6]");

  const control::ModelError m = control::model_error(actual, model, o, actual_path, model_path);
  if (const auto out = a.value("out")) write_lines(*out, m);
  std::printf("%s as the model of %s: traditional alpha %g, %g-%g Hz, %td lines\n",
              model_path.c_str(), actual_path.c_str(), o.alpha, o.band_hz[0], o.band_hz[1],
              m.f_hz.size());
  print_rows(m, width);
  Eigen::Index worst = 0;
  m.radius.maxCoeff(&worst);
  Eigen::Index phase_line = 0;
  m.max_phase_deg.maxCoeff(&phase_line);
  const Eigen::Index diverging = m.diverging_lines();
  const Eigen::Index uncorrected = m.uncorrected_lines();
  if (diverging == 0 && uncorrected > 0) {
    std::printf(
        "does not converge on %td of %td lines: rcond %g leaves a direction of the "
        "model uncorrected there (radius 1); largest phase error %.1f deg at %.2f Hz\n",
        uncorrected, m.f_hz.size(), o.rcond, m.max_phase_deg[phase_line], m.f_hz[phase_line]);
    return kExitFailure;
  }
  if (diverging == 0) {
    // ||E|| falls by the radius per iteration: a decade takes ln(10) / -ln(radius).
    std::printf(
        "converges on every line: slowest radius %.3f at %.2f Hz (about %.0f "
        "iterations per decade of error); largest phase error %.1f deg at %.2f Hz\n",
        m.radius[worst], m.f_hz[worst], std::log(10.0) / -std::log(m.radius[worst]),
        m.max_phase_deg[phase_line], m.f_hz[phase_line]);
    return kExitOk;
  }
  std::printf(
      "diverges on %td of %td lines: worst radius %.3f at %.2f Hz; largest phase error "
      "%.1f deg at %.2f Hz%s\n",
      diverging, m.f_hz.size(), m.radius[worst], m.f_hz[worst], m.max_phase_deg[phase_line],
      m.f_hz[phase_line],
      m.max_phase_deg[phase_line] > 90.0 ? " (beyond 90 deg no alpha > 0 converges there)"
                                         : " (a smaller alpha converges)");
  return kExitFailure;
}

int run(const std::vector<std::string>& args) {
  return dispatch_verbs("frf", kUsage,
                        {{"perturb", &perturb}, {"check", &check}, {"compare", &compare}}, args);
}

}  // namespace frf_verbs

const CommandGroup& frf_group() {
  static const CommandGroup group{"frf", "FRF files: perturb, check, compare (offline)",
                                  frf_verbs::kUsage, &frf_verbs::run};
  return group;
}

}  // namespace shake::daemon::shakectl
