// Drive iteration on a real record, line by line (not a benchmark): the diagnosis of issue 15.
// Identifies the FRF on a rig (loaded or bare), builds a six-channel reference from the shipped
// El Centro 1940 record (NGA-West2, three components at full length: X1 = 180, Y1 = 270, Z1 =
// UP, table 2 the same 0.1 s later), optionally padded with quiet to a longer record, and runs
// one method on the loaded rig in virtual time. After every run it prints the worst channel's
// relative RMSE and, per active line, what the adaptive update did: |alpha_k| against the
// learning gain, how many lines each safeguard took, and the per-line signal-to-noise.
//   build/bench/iteration_study [--method adaptive|traditional|...] [--iterations N]
//       [--gain A] [--frf loaded|bare] [--duration-s S]   (S: total length, quiet padded)
//       [--band-hz B] [--first-gain G]                    (the secant method's settings)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "control/identify/frf_interpolate.hpp"
#include "control/identify/impedance.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/metrics/run_metrics.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "el_centro.hpp"

namespace {

using namespace shake;
using bench::el_centro_reference;
using bench::rig_named;
using control::iterate::BroydenOutcome;
using control::iterate::GainSource;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

/// Per active line: |alpha_k| quantiles, gain sources, Broyden outcomes, SNR quantiles.
void print_lines(const control::iterate::SpectralIteration& core, double learning_gain) {
  const auto& st = core.state();
  const Eigen::VectorXd r = st.reference.colwise().norm().transpose();
  const Eigen::VectorXd nn = st.noise_floor.colwise().norm().transpose();
  const Eigen::VectorXd e = core.error().colwise().norm().transpose();
  std::vector<double> mag, snr_r, snr_step;
  int src[5] = {0, 0, 0, 0, 0}, bro[4] = {0, 0, 0, 0}, active = 0, frozen = 0;
  for (Eigen::Index l = 0; l < st.lines(); ++l) {
    if (!st.active[l]) continue;
    ++active;
    frozen += st.frozen[l];
    ++src[static_cast<int>(st.gain_source[l])];
    ++bro[static_cast<int>(st.broyden[l])];
    if (st.gain_source[l] == GainSource::Measured || st.gain_source[l] == GainSource::Clamped) {
      mag.push_back(std::abs(st.alpha[l]));
    }
    snr_r.push_back(r[l] / nn[l]);
    // The learning step's response over the noise of a run difference: alpha ||E|| / (sqrt2 N).
    snr_step.push_back(learning_gain * e[l] / (std::sqrt(2.0) * nn[l]));
  }
  std::printf(
      "    lines %d (frozen %d): alpha_k measured %d clamped %d noise-fallback %d; |alpha_k| "
      "p10 %.3f median %.3f p90 %.3f (learning gain %.2f)\n",
      active, frozen, src[2], src[3], src[4], quantile(mag, 0.1), quantile(mag, 0.5),
      quantile(mag, 0.9), learning_gain);
  std::printf(
      "    Broyden updated %d degenerate %d noise %d; SNR ||R||/||N|| p10 %.1f median %.1f; "
      "learning step over run-difference noise p10 %.2f median %.2f p90 %.2f\n",
      bro[1], bro[2], bro[3], quantile(snr_r, 0.1), quantile(snr_r, 0.5), quantile(snr_step, 0.1),
      quantile(snr_step, 0.5), quantile(snr_step, 0.9));
}

}  // namespace

int main(int argc, char** argv) {
  std::string method = "adaptive", frf_rig = "loaded";
  int iterations = 4;
  double duration_s = 0.0, gain = 0.0, band_hz = 0.0, first_gain = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--method") {
      method = argv[i + 1];
    } else if (flag == "--iterations") {
      iterations = std::atoi(argv[i + 1]);
    } else if (flag == "--gain") {
      gain = std::atof(argv[i + 1]);
    } else if (flag == "--frf") {
      frf_rig = argv[i + 1];
    } else if (flag == "--band-hz") {
      band_hz = std::atof(argv[i + 1]);
    } else if (flag == "--first-gain") {
      first_gain = std::atof(argv[i + 1]);
    } else if (flag == "--duration-s") {
      duration_s = std::atof(argv[i + 1]);
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  config::RigConfig rig = rig_named("sim.yaml");
  const auto parsed = config::iteration_method_from_name(method);
  if (!parsed) {
    std::fprintf(stderr, "unknown method %s\n", method.c_str());
    return 2;
  }
  rig.iteration.method = *parsed;
  if (gain > 0) rig.iteration.gain = gain;
  if (band_hz > 0) rig.iteration.secant_band_hz = band_hz;
  if (first_gain > 0) rig.iteration.secant_first_gain = first_gain;

  // The FRF: identified on the loaded rig, or on the bare tables (then used loaded).
  control::Frf frf;
  {
    const auto id_rig = rig_named(frf_rig == "bare" ? "sim-bare.yaml" : "sim.yaml");
    daemon::RigSession session(id_rig, true);
    if (!session.start().ok()) return 1;
    session.hydraulics_on(session.ticket());
    daemon::SessionPlayer player(session, session.ticket());
    frf = daemon::identify_rig(id_rig, player, {}).frf;
  }
  daemon::RigSession session(rig, true);
  if (!session.start().ok()) return 1;
  session.hydraulics_on(session.ticket());
  daemon::SessionPlayer player(session, session.ticket());
  daemon::RunOutcome outcome{};
  const auto noise = daemon::measure_noise(rig, player, {}, outcome);

  const control::Reference ref = el_centro_reference(rig, duration_s);
  const Eigen::Index n = ref.g.rows();
  const auto h = control::interpolate_frf(frf, n, rig.fs_hz);
  const auto j0 = control::regularised_inverse(h, rig.identification.rcond, rig.iteration.band_hz,
                                               control::run_grid(n, rig.fs_hz));
  control::iterate::DriveIterator it(rig, ref.g, j0,
                                     daemon::noise_spectrum_for_run(noise.floor, n));
  std::printf("El Centro 1940, %.1f s (%.4f Hz lines), FRF %s, method %s\n", ref.duration_s(),
              rig.fs_hz / static_cast<double>(n), frf_rig.c_str(), method.c_str());
  control::metrics::MetricsSettings ms;
  ms.band_hz = rig.iteration.band_hz;
  {
    // The floor of rmse_rel: the in-band noise of one run against the reference's RMS.
    const Eigen::Index m = std::min(noise.response_g.rows(), n);
    // A quiet target of the noise run's length (rmse_abs only: its RMS is that of a tiny sine).
    Eigen::MatrixXd target(m, ref.g.cols());
    for (Eigen::Index i = 0; i < m; ++i)
      target.row(i).setConstant(1e-9 * std::sin(0.01 * static_cast<double>(i)));
    const auto nm =
        control::metrics::evaluate_run(target, target + noise.response_g.topRows(m), rig.fs_hz, ms);
    std::printf("  in-band noise of one run / reference RMS:");
    for (std::size_t c = 0; c < nm.channels.size(); ++c) {
      const double rms =
          std::sqrt(ref.g.col(static_cast<Eigen::Index>(c)).squaredNorm() / static_cast<double>(n));
      std::printf(" %.2f %%", 100 * nm.channels[c].error.rmse_abs / rms);
    }
    std::printf("\n");
  }
  for (;;) {
    const auto& plan = it.next_run();
    if (plan.kind == control::RunKind::Control && plan.iteration > iterations) break;
    if (plan.refused) {
      std::printf("  refused: %s\n", plan.refusal.c_str());
      break;
    }
    const auto played = player.play(plan.kind, plan.drive, {});
    const bool control_run = plan.kind == control::RunKind::Control;
    const int k = plan.iteration;
    it.record_response(played.response_g);
    if (control_run) {
      const auto m = control::metrics::evaluate_run(ref.g, played.response_g, rig.fs_hz, ms);
      double worst = 0;
      for (const auto& c : m.channels) worst = std::max(worst, c.error.rmse_rel);
      std::printf("  k=%d runs %d worst rmse_rel %.2f %% (", k, it.table_runs(), 100 * worst);
      for (const auto& c : m.channels) std::printf(" %.1f", 100 * c.error.rmse_rel);
      std::printf(" )\n");
    } else {
      std::printf("  learning run %d:\n", k);
      print_lines(it.core(), rig.iteration.learning_gain);
    }
  }
  return 0;
}
