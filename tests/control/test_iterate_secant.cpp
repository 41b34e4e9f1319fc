// The secant method on linear MIMO models with closed-form behaviour (secant_kernels.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "control/iterate/spectral_iteration.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate::iterate_secant_test {
namespace {

using testing::LinearPlant;

constexpr Eigen::Index kChannels = 6;

config::IterationConfig secant_settings(double first_gain = 1.0) {
  config::IterationConfig s;
  s.method = config::IterationMethod::Secant;
  s.secant_first_gain = first_gain;
  s.tolerance = 0.0;
  return s;
}

void play(SpectralIteration& it, LinearPlant& plant) {
  ASSERT_EQ(it.next_kind(), RunKind::Control) << "the secant method has no learning runs";
  it.record_response(plant.respond(it.planned_drive()));
}

/// H = G_b H0 with one model error G_b per band of `band` lines: what the band fit assumes.
LineMatrices banded_error(Eigen::Index lines, Eigen::Index band, std::mt19937_64& rng,
                          double spread) {
  const LineMatrices per_band =
      testing::random_near_identity(kChannels, (lines + band - 1) / band, rng, spread);
  LineMatrices g(kChannels, kChannels, lines);
  for (Eigen::Index l = 0; l < lines; ++l) g[l] = per_band[l / band];
  return g;
}

/// J0 = H^-1, turned by 180 degrees (-H^-1) on the lines where `turned` holds.
template <class Pred>
LineMatrices inverse_turned(const LinearPlant& plant, Pred turned) {
  LineMatrices j0 = testing::inverse(plant.h);
  for (Eigen::Index l = 0; l < j0.lines(); ++l) {
    if (turned(l)) j0[l] *= -1.0;
  }
  return j0;
}

TEST(IterateSecant, EveryRunIsAControlRun) {
  std::mt19937_64 rng(1);
  LinearPlant plant{testing::random_near_identity(kChannels, 120, rng, 0.3)};
  const Spectra r = testing::random_spectra(kChannels, 120, rng);
  SpectralIteration it(r, testing::inverse(plant.h), secant_settings());
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(it.iteration(), k);
    play(it, plant);
  }
  EXPECT_EQ(it.table_runs(), 4);
  EXPECT_EQ(it.state().learning_runs, 0);
}

TEST(IterateSecant, ExactFrfEndsInOneStep) {
  // D0 = J0 R gives E0 = -d (the repeatable disturbance); the Newton step U1 = R + E0 plays
  // C1 = R + E0 + d = R exactly.
  std::mt19937_64 rng(2);
  LinearPlant plant{testing::random_near_identity(kChannels, 120, rng, 0.3)};
  plant.disturbance = testing::random_spectra(kChannels, 120, rng, 0.2);
  const Spectra r = testing::random_spectra(kChannels, 120, rng);
  SpectralIteration it(r, testing::inverse(plant.h), secant_settings());
  play(it, plant);
  EXPECT_NEAR(it.error().norm(), plant.disturbance.norm(), 1e-9);
  play(it, plant);
  EXPECT_LT(it.error().norm(), 1e-10 * r.norm());
}

TEST(IterateSecant, ExactFrfEndsInOneStepAtTwelveAndTwentyFourChannels) {
  // The rigs of issue 27: every DOF of two and of four tables (the kernels' stack bound).
  for (const Eigen::Index n : {Eigen::Index{12}, Eigen::Index{24}}) {
    std::mt19937_64 rng(70 + static_cast<std::uint64_t>(n));
    LinearPlant plant{testing::random_near_identity(n, 60, rng, 0.3)};
    plant.disturbance = testing::random_spectra(n, 60, rng, 0.2);
    const Spectra r = testing::random_spectra(n, 60, rng);
    SpectralIteration it(r, testing::inverse(plant.h), secant_settings());
    play(it, plant);
    EXPECT_NEAR(it.error().norm(), plant.disturbance.norm(), 1e-9 * r.norm()) << "n " << n;
    play(it, plant);
    EXPECT_LT(it.error().norm(), 1e-10 * r.norm()) << "n " << n;
  }
}

TEST(IterateSecant, FirstStepIsTraditionalWithTheFirstGain) {
  // Before any secant pair the model error is taken as I: D1 = D0 + g0 J0 E0, the traditional
  // step of alpha = g0 (noise-free, so the Wiener weight is 1). The model error here is a
  // random matrix per line: no one gain explains half of D0's error around any line, so D0's
  // run against rest leaves the first step alone.
  std::mt19937_64 rng(3);
  LinearPlant plant{testing::random_near_identity(kChannels, 96, rng, 0.4)};
  const Spectra r = testing::random_spectra(kChannels, 96, rng);
  const LineMatrices j0 = testing::inverse(testing::random_near_identity(kChannels, 96, rng, 0.2));
  config::IterationConfig trad = secant_settings();
  trad.method = config::IterationMethod::Traditional;
  trad.gain = 0.6;
  SpectralIteration secant(r, j0, secant_settings(0.6));
  SpectralIteration traditional(r, j0, trad);
  LinearPlant twin = plant;
  play(secant, plant);
  play(traditional, twin);
  EXPECT_LT((secant.planned_drive() - traditional.planned_drive()).norm(),
            1e-12 * traditional.planned_drive().norm());
}

TEST(IterateSecant, AGainErrorSharedByNeighbouringLinesIsUndoneByTheFirstStep) {
  // H J0 = c I with c = 0.5 exp(2i) on every line (an FRF off by half its gain and 115
  // degrees): D0's run against rest gives C0 = c R, the first step U1 = R + E0 / c = R / c,
  // and C1 = R. A step of E0 alone multiplies the error by 1 - c, |1 - c| = 1.29: it diverges.
  std::mt19937_64 rng(9);
  const Eigen::Index lines = 96;
  LinearPlant plant{testing::random_near_identity(kChannels, lines, rng, 0.3)};
  LineMatrices j0 = testing::inverse(plant.h);
  for (Eigen::Index l = 0; l < lines; ++l) j0[l] *= std::polar(0.5, 2.0);
  const Spectra r = testing::random_spectra(kChannels, lines, rng);
  SpectralIteration it(r, j0, secant_settings());
  play(it, plant);
  play(it, plant);
  EXPECT_LT(it.error().norm(), 1e-9 * r.norm());
}

TEST(IterateSecant, ModelErrorConstantOverEachBandIsLearntFromOnePair) {
  // H = G_b H0: run 0, a first step of 0.5 (its pair u = 0.5 E0, y = G u spans C^6 over a band
  // of 12 random lines), then the step with W = G^-1 fitted exactly: C2 = G U1 + E1 = R.
  std::mt19937_64 rng(4);
  const Eigen::Index lines = 240;
  const LineMatrices h0 = testing::random_near_identity(kChannels, lines, rng, 0.3);
  const LineMatrices g = banded_error(lines, 12, rng, 0.5);
  LinearPlant plant{testing::product(g, h0)};
  const Spectra r = testing::random_spectra(kChannels, lines, rng);
  SpectralIteration it(r, testing::inverse(h0), secant_settings(0.5));
  ASSERT_EQ(it.state().band_lines, 12);  // no line spacing given: the smallest band, 2 n
  play(it, plant);
  const double e0 = it.error().norm();
  play(it, plant);
  EXPECT_GT(it.error().norm(), 0.2 * e0);  // a half step on a 50 % model error
  play(it, plant);
  // Exact but for the band's ridge (1e-12 of its normal matrix's trace when there is no noise)
  // on a normal matrix of 12 random lines: 1.4e-6 ||R|| with clang 14 -O1, under 1e-6 with
  // gcc -O2. The model error itself was 50 %.
  EXPECT_LT(it.error().norm(), 1e-5 * r.norm());
}

TEST(IterateSecant, PhaseErrorOf180DegreesIsUndoneByTheFirstStepWhereD0ShowsIt) {
  // J0 = -H^-1 on half the bands (Eq. 13 diverges there for every positive alpha). D0's run
  // against rest shows C0 = -R there: one gain (-1) explains all of D0's error around those
  // lines, and the first step E0 / c ends it, where a step of E0 alone doubled the error. On
  // the two lines next to each band's edge the window (+-2 lines) mixes both signs: they are
  // left to the second step, whose pair measures each band's G exactly.
  std::mt19937_64 rng(5);
  const Eigen::Index lines = 240;
  LinearPlant plant{testing::random_near_identity(kChannels, lines, rng, 0.3)};
  const LineMatrices j0 = inverse_turned(plant, [](Eigen::Index l) { return (l / 12) % 2 == 1; });
  const Spectra r = testing::random_spectra(kChannels, lines, rng);
  SpectralIteration it(r, j0, secant_settings());
  play(it, plant);
  const double e0 = it.error().norm();
  play(it, plant);
  double inner = 0.0;  // lines whose window lies inside their band
  for (Eigen::Index l = 0; l < lines; ++l) {
    const Eigen::Index edge = std::min(l % 12, 11 - l % 12);
    if (edge >= 2) inner += it.error().col(l).squaredNorm();
  }
  EXPECT_LT(std::sqrt(inner), 1e-9 * r.norm());
  EXPECT_LT(it.error().norm(), 1.8 * e0);  // a first step of E0 alone: 2 e0
  play(it, plant);
  EXPECT_LT(it.error().norm(), 1e-6 * r.norm());
}

TEST(IterateSecant, ABandHalfTurnedBy180DegreesIsUndone) {
  // J0 = -H^-1 on the first half of every band's lines, with noise: D0's gains are -1 and 1
  // inside each band and their mean is about 0, a prior that the band falls back from (to
  // the FRF); the lines' own scalars take the error down to the noise of the runs (2.1 times
  // one run's noise after 6 runs). The fallback matters where few pairs excite a direction of
  // G, which this random reference does not have: here the error is the same without it.
  std::mt19937_64 rng(10);
  const Eigen::Index lines = 240;
  LinearPlant plant{testing::random_near_identity(kChannels, lines, rng, 0.3)};
  const LineMatrices j0 = inverse_turned(plant, [](Eigen::Index l) { return l % 12 < 6; });
  plant.noise_rms = 0.01;
  const Spectra r = testing::random_spectra(kChannels, lines, rng);
  SpectralIteration it(r, j0, secant_settings(), plant.noise_floor());
  ASSERT_EQ(it.state().band_lines, 12);
  for (int k = 0; k < 6; ++k) play(it, plant);
  const double noise = plant.noise_rms * std::sqrt(static_cast<double>(kChannels * lines));
  EXPECT_LT(it.error().norm(), 3.0 * noise);
}

TEST(IterateSecant, PhaseErrorThatTurnsInsideABandIsUndone) {
  // Regression (issue 15): J0 = exp(-i theta) H^-1 with theta ramping from 0 to 180 degrees
  // across one band of 12 lines (the smooth edge of an FRF turned by 180 degrees). No single
  // G fits that band, and its step alone left lines far from the band's mean phase with a
  // radius |1 - W G_l| > 1 (without it: 0.49, 0.42, 0.60, 0.97 ||R|| after runs 3-6); each
  // line's own scalar model ends it.
  std::mt19937_64 rng(8);
  const Eigen::Index lines = 48;
  LinearPlant plant{testing::random_near_identity(kChannels, lines, rng, 0.3)};
  LineMatrices j0 = testing::inverse(plant.h);
  for (Eigen::Index l = 0; l < lines; ++l) {
    const double turn = std::clamp(static_cast<double>(l - 12) / 11.0, 0.0, 1.0);
    j0[l] *= std::polar(1.0, -M_PI * turn);
  }
  const Spectra r = testing::random_spectra(kChannels, lines, rng);
  SpectralIteration it(r, j0, secant_settings());
  ASSERT_EQ(it.state().band_lines, 12);
  play(it, plant);
  for (int k = 0; k < 5; ++k) play(it, plant);
  EXPECT_LT(it.error().norm(), 1e-6 * r.norm());
}

TEST(IterateSecant, RepeatableResponseWhereTheReferenceIsQuietIsRemoved) {
  // Regression (issue 15's vertical floor): the rig's own repeatable motion on lines where the
  // reference has nothing (harmonics at the band's top) was never iterated, since a line took
  // part only where the reference stood above the noise. Lines 180-239 here: R = 0, a
  // disturbance 10 times the noise; the secant method must take it down to the noise.
  std::mt19937_64 rng(7);
  const Eigen::Index lines = 240;
  LinearPlant plant{testing::random_near_identity(kChannels, lines, rng, 0.3)};
  plant.noise_rms = 0.01;
  Spectra r = testing::random_spectra(kChannels, lines, rng);
  r.rightCols(60).setZero();
  plant.disturbance = Spectra::Zero(kChannels, lines);
  plant.disturbance.rightCols(60) = testing::random_spectra(kChannels, 60, rng, 0.1);
  SpectralIteration it(r, testing::inverse(plant.h), secant_settings(), plant.noise_floor());
  for (int k = 0; k < 4; ++k) it.record_response(plant.respond(it.planned_drive()));
  const double quiet_error = it.error().rightCols(60).norm();
  const double noise = plant.noise_rms * std::sqrt(static_cast<double>(kChannels * 60));
  EXPECT_LT(quiet_error, 2.0 * noise) << "disturbance " << plant.disturbance.norm();
}

/// Worst of the per-run relative errors ||E|| / ||R|| over `runs` table runs.
double error_after(SpectralIteration& it, LinearPlant& plant, int runs) {
  for (int k = 0; k < runs; ++k) it.record_response(plant.respond(it.planned_drive()));
  return it.error().norm() / it.reference().norm();
}

TEST(IterateSecant, AtALongRecordsSignalToNoiseItBeatsThePapersMethodPerTableRun) {
  // A long record's lines: each carries little energy against the noise of a run, so a line's
  // learning response is at the noise level and the paper's alpha_k falls back to the learning
  // gain (docs/iteration.md, "The adaptive method on long records"). The bands average the
  // noise out.
  std::mt19937_64 rng(6);
  const Eigen::Index lines = 1200;
  const LineMatrices h0 = testing::random_near_identity(kChannels, lines, rng, 0.3);
  const LineMatrices g = banded_error(lines, 40, rng, 0.4);
  const Spectra r = testing::random_spectra(kChannels, lines, rng);
  LinearPlant plant{testing::product(g, h0)};
  plant.noise_rms = 0.03;
  LinearPlant twin = plant;
  config::IterationConfig sec = secant_settings(0.7);
  sec.secant_band_hz = 40.0;  // 40 lines at 1 Hz spacing
  SpectralIteration secant(r, testing::inverse(h0), sec, plant.noise_floor(), 1.0);
  ASSERT_EQ(secant.state().band_lines, 40);
  config::IterationConfig ada = sec;
  ada.method = config::IterationMethod::Adaptive;
  SpectralIteration adaptive(r, testing::inverse(h0), ada, plant.noise_floor());
  const double s4 = error_after(secant, plant, 4);
  const double a7 = error_after(adaptive, twin, 7);
  const double floor = 0.03 * std::sqrt(static_cast<double>(kChannels * lines)) / r.norm();
  std::printf("||E||/||R||: secant after 4 runs %.4f, adaptive after 7 %.4f, noise %.4f\n", s4, a7,
              floor);
  EXPECT_LT(s4, 2.0 * floor);
  EXPECT_LT(s4, 0.5 * a7);
}

}  // namespace
}  // namespace shake::control::iterate::iterate_secant_test
