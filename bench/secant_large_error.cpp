// The secant method against a 180-degree FRF error on the rig, line by line (not a benchmark):
// the diagnosis of why it diverged (issue 15). The paper_table scenario (synthetic earthquake
// seed 1, 20 s; the loaded rig's FRF turned by 180 degrees over 5-15 Hz with 1 Hz edges), run
// through the drive iterator in virtual time. After every run, per 1 Hz of the band:
//   G phase   the true model error's phase, G_l = H J0 (H: the accurate FRF), its range
//   fit       || G_band - G_l || / || G_l ||, median over the lines (how well one model fits)
//   rho>1     lines where the step the iterator plans next would not shrink the error on the
//             true plant: spectral radius of I - s W G_l > 1 (s the step's scalar per line)
//   own       lines that step with their own scalar model (secant_kernels.hpp)
//   grow      median of ||E_k|| / ||E_k-1|| over the band's lines (measured)
//   E/R       the band's error against its reference after the run
//   lin       || C - H D || / || C ||: what the linear model with the accurate FRF misses
//             (the FRF's own error plus the rig's nonlinearity at this drive level)
// and the drive's scale and limit margins.
//   build/bench/secant_large_error [--iterations N] [--method M] [--phase-deg P] [--reference CSV]
// (--reference: a six-channel reference CSV, e.g. from `shakectl reference build`, instead of
// the synthetic one.)
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "control/identify/frf_interpolate.hpp"
#include "control/identify/frf_perturb.hpp"
#include "control/identify/impedance.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/iterate/secant_kernels.hpp"
#include "control/metrics/run_metrics.hpp"
#include "control/reference/synthetic_earthquake.hpp"
#include "daemon/core/rig_inputs.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"

namespace {

using namespace shake;
using Eigen::Index;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double phase_deg(const Eigen::MatrixXcd& g) {
  return std::arg(g.trace()) * 180.0 / M_PI;
}

/// G_b of a band from the iterator's sums and its prior c0 (the mean of its lines'), as
/// secant_kernels.hpp fits it (its ridge replaced by a small one: the large error's pairs
/// dominate it).
Eigen::MatrixXcd band_fit(const control::iterate::IterationState& st, Index b) {
  const Index n = st.channels();
  const Eigen::MatrixXcd uu = st.band_uu[b];
  const Eigen::MatrixXcd yu = st.band_yu[b];
  if (uu.diagonal().real().sum() <= 0.0) return Eigen::MatrixXcd::Identity(n, n);
  const Index first = b * st.band_lines, last = std::min(st.lines(), first + st.band_lines);
  const std::complex<double> c0 = control::iterate::detail::band_prior(st, first, last);
  const double lambda = 1e-6 * uu.diagonal().real().sum() / static_cast<double>(n);
  const Eigen::MatrixXcd a = uu + lambda * Eigen::MatrixXcd::Identity(n, n);
  const Eigen::MatrixXcd y = yu + lambda * c0 * Eigen::MatrixXcd::Identity(n, n);
  return (a.adjoint().ldlt().solve(y.adjoint())).adjoint();
}

}  // namespace

int main(int argc, char** argv) {
  int iterations = 6;
  double phase = 180.0;
  std::string method = "secant";
  std::string reference_csv;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--iterations") {
      iterations = std::atoi(argv[i + 1]);
    } else if (flag == "--method") {
      method = argv[i + 1];
    } else if (flag == "--phase-deg") {
      phase = std::atof(argv[i + 1]);
    } else if (flag == "--reference") {
      reference_csv = argv[i + 1];
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  config::RigConfig rig =
      config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  const auto parsed = config::iteration_method_from_name(method);
  if (!parsed) return 2;
  rig.iteration.method = *parsed;
  daemon::RigSession session(rig, true);
  if (!session.start().ok()) return 1;
  session.hydraulics_on(session.ticket());
  daemon::SessionPlayer player(session, session.ticket());
  const daemon::IdentifyResult id = daemon::identify_rig(rig, player, {});
  if (id.outcome != daemon::RunOutcome::Completed) return 1;
  control::FrfPerturbation p;
  p.phase_deg = phase;
  p.band_hz = {5.0, 15.0};
  const control::Frf wrong = control::perturb_frf(id.frf, p);

  const control::Reference ref = reference_csv.empty()
                                     ? control::synthetic_earthquake({}, 1)
                                     : daemon::load_rig_reference(rig, reference_csv, {}).reference;
  const Index samples = ref.g.rows();
  const double df = rig.fs_hz / static_cast<double>(samples);
  const auto h = control::interpolate_frf(id.frf, samples, rig.fs_hz);
  const auto j0 = control::regularised_inverse(control::interpolate_frf(wrong, samples, rig.fs_hz),
                                               rig.identification.rcond, rig.iteration.band_hz,
                                               control::run_grid(samples, rig.fs_hz));
  control::iterate::DriveIterator it(rig, ref.g, j0,
                                     daemon::noise_spectrum_for_run(id.noise.floor, samples));
  control::metrics::MetricsSettings ms;
  ms.band_hz = rig.iteration.band_hz;
  std::printf("secant_large_error: %s, phase %.0f deg over 5-15 Hz, %.4f Hz lines\n",
              method.c_str(), phase, df);
  control::RealFft fft(samples, ref.g.cols());
  control::Spectra c_spec, d_spec;
  Eigen::VectorXd e_prev;
  for (;;) {
    const auto& plan = it.next_run();
    if (plan.kind == control::RunKind::Control && plan.iteration > iterations) break;
    if (plan.refused) {
      std::printf("  refused: %s\n", plan.refusal.c_str());
      break;
    }
    double worst_margin = 1e9;
    std::string worst_item;
    for (const auto& item : plan.limits.items) {
      if (item.margin_percent < worst_margin) {
        worst_margin = item.margin_percent;
        worst_item = item.channel + " " + control::iterate::limit_quantity_name(item.quantity);
      }
    }
    const auto played = player.play(plan.kind, plan.drive, {});
    fft.forward(played.response_g, c_spec);
    fft.forward(plan.drive, d_spec);
    const bool control_run = plan.kind == control::RunKind::Control;
    it.record_response(played.response_g);
    if (!control_run) continue;
    const auto m = control::metrics::evaluate_run(ref.g, played.response_g, rig.fs_hz, ms);
    double worst = 0;
    for (const auto& c : m.channels) worst = std::max(worst, c.error.rmse_rel);
    std::printf(
        "k=%d runs %d worst rmse_rel %.1f %%, drive scale %.3f, tightest limit %s margin %.1f %%\n",
        plan.iteration, it.table_runs(), 100 * worst, plan.scale, worst_item.c_str(), worst_margin);
    const auto& st = it.core().state();
    const Eigen::VectorXd e_now = it.core().error().colwise().norm().transpose();
    std::printf(
        "  band Hz | G phase (min..max) | fit | rho>1 of lines | own | grow | lin | step/||E|| | "
        "E/R |\n");
    for (double f0 = 3.0; f0 < 17.0; f0 += 1.0) {
      std::vector<double> fit, grow, ph, steprel;
      int diverging = 0, lines = 0, own_lines = 0;
      double lin_num = 0, lin_den = 0, e_num = 0, r_den = 0;
      for (Index l = static_cast<Index>(std::ceil(f0 / df)); static_cast<double>(l) * df < f0 + 1.0;
           ++l) {
        if (st.active[l] == 0) continue;
        ++lines;
        const Eigen::MatrixXcd g_true = h[l] * j0[l];
        ph.push_back(phase_deg(g_true));
        const Eigen::Index b = st.band_lines > 0 ? l / st.band_lines : 0;
        const Eigen::MatrixXcd gb = st.band_lines > 0 ? band_fit(st, b) : g_true;
        fit.push_back((gb - g_true).norm() / g_true.norm());
        // The planned step U' - U = s W E; s W in the line's own terms: (Up - U) = M E.
        if (st.band_lines > 0) {
          const Eigen::VectorXcd e = st.reference.col(l) - st.response.col(l);
          const Eigen::VectorXcd du = st.model_planned.col(l) - st.model_input.col(l);
          steprel.push_back(du.norm() / std::max(e.norm(), 1e-300));
          const std::complex<double> s = st.alpha[l];  // the step's gain and line factor
          const double n2 = st.noise_floor.col(l).squaredNorm();
          std::complex<double> c;
          const bool own = control::iterate::detail::line_scalar_model(
              st, l, 2.0 * n2 / static_cast<double>(g_true.rows()), n2, c);
          own_lines += own ? 1 : 0;
          const Eigen::MatrixXcd w =
              own ? Eigen::MatrixXcd(Eigen::MatrixXcd::Identity(g_true.rows(), g_true.rows()) / c)
                  : Eigen::MatrixXcd(gb.completeOrthogonalDecomposition().pseudoInverse());
          const Eigen::MatrixXcd t =
              Eigen::MatrixXcd::Identity(g_true.rows(), g_true.rows()) - s * w * g_true;
          const double rho = t.eigenvalues().cwiseAbs().maxCoeff();
          if (rho > 1.0) ++diverging;
        }
        if (e_prev.size() > 0 && e_prev[l] > 0) grow.push_back(e_now[l] / e_prev[l]);
        const Eigen::VectorXcd lin = c_spec.col(l) - h[l] * d_spec.col(l);
        lin_num += lin.squaredNorm();
        lin_den += c_spec.col(l).squaredNorm();
        e_num += e_now[l] * e_now[l];
        r_den += st.reference.col(l).squaredNorm();
      }
      if (lines == 0) continue;
      std::printf(
          "  %4.0f-%-3.0f | %7.1f (%6.1f..%6.1f) | %.2f | %3d of %3d | %3d | %.2f | %.3f | %.2f | "
          "%.3f |\n",
          f0, f0 + 1, median(ph), *std::min_element(ph.begin(), ph.end()),
          *std::max_element(ph.begin(), ph.end()), median(fit), diverging, lines, own_lines,
          median(grow), std::sqrt(lin_num / std::max(lin_den, 1e-300)), median(steprel),
          std::sqrt(e_num / std::max(r_den, 1e-300)));
    }
    e_prev = e_now;
  }
  return 0;
}
