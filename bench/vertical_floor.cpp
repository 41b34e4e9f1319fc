// Why the vertical channels stop at 5-6.5 % on El Centro (issue 15), one experiment per
// candidate (not a benchmark). On the loaded rig with its own FRF, the secant method runs
// `--runs` control runs (default 6); its last drive D is then played again twice and once at
// half level. Per channel, relative to the reference's RMS in the control band:
//   error       ||R - C|| of the last run
//   noise       ||C_a - C_b|| / sqrt 2: one run's own noise (two plays of the same drive)
//   repeatable  the error of the mean of two plays, its noise (noise / sqrt 2) removed
//   nonlinear   ||C(D) - 2 C(D / 2)||, its noise (sqrt 5 noise) removed: what does not scale
// and where the error's energy lies against the reference's, per frequency band.
//   build/bench/vertical_floor [--runs N] [--frf loaded|bare] [--reference CSV]
//                              [--coulomb-friction N] [--friction-compensation N]
//                              [--compensation-smoothing MPS] [--per-run-bands]
// (--reference: a six-channel reference CSV, e.g. from `shakectl reference build`; El Centro
// by default. --coulomb-friction: every actuator's Coulomb friction instead of the config's,
// on the rig identified and iterated alike: 0 shows what the friction makes of the vertical
// error. --friction-compensation: the servo's friction feed-forward at N per actuator
// (servo.friction_compensation; --compensation-smoothing its vs). --per-run-bands: each
// run's error per band too, relative to the channel's RMS.)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "control/identify/frf_interpolate.hpp"
#include "control/identify/impedance.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/signal/fft.hpp"
#include "daemon/core/rig_inputs.hpp"
#include "daemon/jobs/identify_job.hpp"
#include "daemon/jobs/table_player.hpp"
#include "el_centro.hpp"

namespace {

using namespace shake;

struct Band {
  double lo, hi;
};
constexpr Band kBands[] = {{0.1, 0.5}, {0.5, 1}, {1, 3},   {3, 6},
                           {6, 10},    {10, 15}, {15, 18}, {18, 20}};

/// Energy per channel of x (samples x channels) in [lo, hi) Hz.
Eigen::VectorXd band_energy(control::RealFft& fft, const Eigen::MatrixXd& x, double fs_hz,
                            double lo, double hi) {
  control::Spectra X;
  fft.forward(x, X);
  const double df = fs_hz / static_cast<double>(fft.samples());
  Eigen::VectorXd e = Eigen::VectorXd::Zero(x.cols());
  for (Eigen::Index l = 0; l < X.cols(); ++l) {
    const double f = static_cast<double>(l) * df;
    if (f >= lo && f < hi) e += X.col(l).cwiseAbs2();
  }
  return e;
}

Eigen::VectorXd in_band(control::RealFft& fft, const Eigen::MatrixXd& x, double fs_hz) {
  return band_energy(fft, x, fs_hz, 0.1, 20.0 + 1e-9);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 6;
  std::string frf_rig = "loaded";
  std::string reference_csv;
  double coulomb_n = -1.0;  // the config's
  double compensation_n = -1.0, compensation_vs = -1.0;
  bool per_run_bands = false;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--per-run-bands") {
      per_run_bands = true;
      --i;
    } else if (i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n", argv[i]);
      return 2;
    } else if (flag == "--coulomb-friction") {
      coulomb_n = std::atof(argv[i + 1]);
    } else if (flag == "--friction-compensation") {
      compensation_n = std::atof(argv[i + 1]);
    } else if (flag == "--compensation-smoothing") {
      compensation_vs = std::atof(argv[i + 1]);
    } else if (flag == "--runs") {
      runs = std::atoi(argv[i + 1]);
    } else if (flag == "--frf") {
      frf_rig = argv[i + 1];
    } else if (flag == "--reference") {
      reference_csv = argv[i + 1];
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  config::RigConfig rig = bench::rig_named("sim.yaml");
  rig.iteration.method = config::IterationMethod::Secant;
  const auto as_asked = [&](config::RigConfig& r) {
    if (coulomb_n >= 0.0) r.actuator.coulomb_friction_n = coulomb_n;
    if (compensation_n >= 0.0) r.servo.friction_compensation.coulomb_n = compensation_n;
    if (compensation_vs > 0.0) r.servo.friction_compensation.smoothing_mps = compensation_vs;
  };
  as_asked(rig);
  control::Frf frf;
  {
    auto id_rig = bench::rig_named(frf_rig == "bare" ? "sim-bare.yaml" : "sim.yaml");
    as_asked(id_rig);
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
  const control::Reference ref = reference_csv.empty()
                                     ? bench::el_centro_reference(rig)
                                     : daemon::load_rig_reference(rig, reference_csv, {}).reference;
  const Eigen::Index n = ref.g.rows();
  const auto h = control::interpolate_frf(frf, n, rig.fs_hz);
  const auto j0 = control::regularised_inverse(h, rig.identification.rcond, rig.iteration.band_hz,
                                               control::run_grid(n, rig.fs_hz));
  control::iterate::DriveIterator it(rig, ref.g, j0,
                                     daemon::noise_spectrum_for_run(noise.floor, n));
  control::RealFft fft(n, ref.g.cols());
  const Eigen::VectorXd r2 = in_band(fft, ref.g, rig.fs_hz);
  const auto rel = [&](const Eigen::VectorXd& e2) { return (e2.array() / r2.array()).sqrt(); };
  const auto row = [](const char* name, const Eigen::ArrayXd& v) {
    std::printf("%-22s", name);
    for (Eigen::Index c = 0; c < v.size(); ++c) std::printf(" %6.2f", 100 * v[c]);
    std::printf("   %%\n");
  };
  std::printf("%s, %.1f s, FRF %s, secant; per channel X1 Y1 Z1 X2 Y2 Z2\n",
              reference_csv.empty() ? "El Centro 1940" : reference_csv.c_str(), ref.duration_s(),
              frf_rig.c_str());
  Eigen::MatrixXd drive, last;
  for (int k = 0; k < runs; ++k) {
    const auto& plan = it.next_run();
    if (plan.refused) {
      std::printf("refused: %s\n", plan.refusal.c_str());
      return 1;
    }
    drive = plan.drive;
    last = player.play(plan.kind, plan.drive, {}).response_g;
    it.record_response(last);
    row(("run " + std::to_string(k + 1) + " error").c_str(),
        rel(in_band(fft, ref.g - last, rig.fs_hz)));
    if (per_run_bands) {
      for (const Band& b : kBands) {
        const Eigen::VectorXd ee = band_energy(fft, ref.g - last, rig.fs_hz, b.lo, b.hi);
        std::printf("   %5.1f-%4.1f Hz", b.lo, b.hi);
        for (Eigen::Index c = 0; c < ee.size(); ++c) {
          std::printf(" %6.2f", 100 * std::sqrt(ee[c] / r2[c]));
        }
        std::printf("\n");
      }
    }
  }
  const Eigen::MatrixXd ca = player.play(control::RunKind::Control, drive, {}).response_g;
  const Eigen::MatrixXd cb = player.play(control::RunKind::Control, drive, {}).response_g;
  const Eigen::MatrixXd half = 0.5 * drive;
  const Eigen::MatrixXd ch = player.play(control::RunKind::Control, half, {}).response_g;
  const Eigen::VectorXd noise2 = 0.5 * in_band(fft, ca - cb, rig.fs_hz);
  const Eigen::VectorXd mean_err2 = in_band(fft, ref.g - 0.5 * (ca + cb), rig.fs_hz);
  const Eigen::VectorXd nonlinear2 = in_band(fft, ca - 2.0 * ch, rig.fs_hz);
  row("replay error", rel(in_band(fft, ref.g - ca, rig.fs_hz)));
  row("noise of one run", rel(noise2));
  row("repeatable error", rel((mean_err2 - 0.5 * noise2).cwiseMax(0.0)));
  row("nonlinear (C - 2 C/2)", rel((nonlinear2 - 5.0 * noise2).cwiseMax(0.0)));
  std::printf("\nshare of the energy per band (%%): reference / error of the replay / noise\n");
  const Eigen::VectorXd err_total = in_band(fft, ref.g - ca, rig.fs_hz);
  for (const Band& b : kBands) {
    const Eigen::VectorXd re = band_energy(fft, ref.g, rig.fs_hz, b.lo, b.hi);
    const Eigen::VectorXd ee = band_energy(fft, ref.g - ca, rig.fs_hz, b.lo, b.hi);
    const Eigen::VectorXd ne = 0.5 * band_energy(fft, ca - cb, rig.fs_hz, b.lo, b.hi);
    std::printf("%5.1f-%4.1f Hz", b.lo, b.hi);
    for (Eigen::Index c = 0; c < re.size(); ++c) {
      std::printf("  %4.1f/%4.1f/%4.1f", 100 * re[c] / r2[c], 100 * ee[c] / err_total[c],
                  100 * ne[c] / noise2[c]);
    }
    std::printf("\n");
  }
  return 0;
}
