// Adaptive complex-Broyden iteration on linear MIMO models with closed-form behaviour.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "control/iterate/spectral_iteration.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate::iterate_adaptive_test {
namespace {

using testing::LinearPlant;

constexpr Eigen::Index kChannels = 6;
constexpr Eigen::Index kLines = 200;

config::IterationConfig adaptive_settings() {
  config::IterationConfig s;
  s.method = config::IterationMethod::Adaptive;
  s.learning_gain = 0.2;
  s.tolerance = 0.0;  // no freezing unless a test asks for it
  s.max_alpha = 2.0;
  return s;
}

/// Plays the next run on the plant and records it; returns the kind that was played.
RunKind play(SpectralIteration& it, LinearPlant& plant, double scale = 1.0) {
  const RunKind kind = it.next_kind();
  it.record_response(plant.respond(scale * it.planned_drive()), scale);
  return kind;
}

/// One adaptive iteration after the first control run: a learning run, then a control run.
void iterate_once(SpectralIteration& it, LinearPlant& plant) {
  ASSERT_EQ(play(it, plant), RunKind::Learning);
  ASSERT_EQ(play(it, plant), RunKind::Control);
}

cplx polar_deg(double mag, double deg) {
  return std::polar(mag, deg * std::numbers::pi / 180.0);
}

TEST(IterateAdaptive, RunSequenceAndCounts) {
  std::mt19937_64 rng(1);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, testing::inverse(plant.h), adaptive_settings());
  EXPECT_EQ(it.next_kind(), RunKind::Control);
  EXPECT_EQ(it.iteration(), 0);
  play(it, plant);
  EXPECT_EQ(it.next_kind(), RunKind::Learning);
  EXPECT_EQ(it.iteration(), 0);
  play(it, plant);
  EXPECT_EQ(it.next_kind(), RunKind::Control);
  EXPECT_EQ(it.iteration(), 1);
  play(it, plant);
  EXPECT_EQ(it.next_kind(), RunKind::Learning);
  EXPECT_EQ(it.table_runs(), 3);
  EXPECT_EQ(it.state().learning_runs, 1);
  EXPECT_EQ(it.state().control_runs, 2);
}

TEST(IterateAdaptive, ExactImpedanceGivesUnitGainAndOneControlRunReachesTheFloor) {
  std::mt19937_64 rng(2);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  plant.disturbance = testing::random_spectra(kChannels, kLines, rng, 0.2);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, testing::inverse(plant.h), adaptive_settings());
  play(it, plant);
  EXPECT_NEAR(it.error().norm(), plant.disturbance.norm(), 1e-9);  // E_0 = -d
  play(it, plant);
  for (Eigen::Index l = 0; l < kLines; ++l) {
    EXPECT_NEAR(std::abs(it.alpha()[l] - 1.0), 0.0, 1e-10) << "line " << l;
    EXPECT_EQ(it.state().gain_source[l], GainSource::Measured);
  }
  play(it, plant);
  EXPECT_LT(it.error().norm(), 1e-10 * r.norm());  // noise-free: the floor is round-off
}

TEST(IterateAdaptive, ExactImpedanceWithNoiseReachesTheNoiseFloorInOneControlRun) {
  std::mt19937_64 rng(3);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  plant.disturbance = testing::random_spectra(kChannels, kLines, rng, 0.2);
  plant.noise_rms = 1e-5;
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, testing::inverse(plant.h), adaptive_settings(), plant.noise_floor());
  play(it, plant);
  play(it, plant);
  for (Eigen::Index l = 0; l < kLines; ++l) EXPECT_NEAR(std::abs(it.alpha()[l] - 1.0), 0.0, 1e-3);
  play(it, plant);
  // E_1 = eps E_0 + n_0 - n_1, where the gain error eps comes from the noise u of the learning
  // response dC = alpha E_0 + u projected on E_0: E|eps E_0|^2 = 2 sigma^2 / alpha^2 per line,
  // E|n_0 - n_1|^2 = 2 n sigma^2. One run's floor is n sigma^2, so
  // ||E_1|| / floor = sqrt(2 + 2 / (alpha^2 n)) = 3.2 for alpha = 0.2, n = 6.
  const double floor = plant.noise_rms * std::sqrt(static_cast<double>(kChannels * kLines));
  const double predicted = std::sqrt(2.0 + 2.0 / (0.04 * static_cast<double>(kChannels)));
  EXPECT_GT(it.error().norm(), 0.85 * predicted * floor);
  EXPECT_LT(it.error().norm(), 1.15 * predicted * floor);
}

TEST(IterateAdaptive, ConstantPhaseErrorOf150DegreesConvergesWithinTwoIterations) {
  std::mt19937_64 rng(4);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const cplx c = polar_deg(0.5, 150.0);  // H J0 = c I
  LineMatrices j0 = testing::inverse(plant.h);
  j0.data() *= c;
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  config::IterationConfig s = adaptive_settings();
  s.max_alpha = 2.5;  // |1/c| = 2 lies inside
  SpectralIteration it(r, j0, s);
  play(it, plant);
  EXPECT_NEAR(it.error().norm(), std::abs(1.0 - c) * r.norm(), 1e-9);
  iterate_once(it, plant);
  for (Eigen::Index l = 0; l < kLines; ++l)
    EXPECT_NEAR(std::abs(it.alpha()[l] - 1.0 / c), 0.0, 1e-9);
  iterate_once(it, plant);
  EXPECT_LT(it.error().norm(), 1e-8 * r.norm());
  EXPECT_EQ(it.table_runs(), 5);
}

TEST(IterateAdaptive, RandomComplexModelErrorNeverIncreasesTheErrorBetweenControlRuns) {
  for (const std::uint64_t seed : {11u, 12u, 13u}) {
    std::mt19937_64 rng(seed);
    LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
    // H J0 = M with M fully random (no identity part): phase errors of any size.
    LineMatrices random_m(kChannels, kChannels, kLines);
    random_m.data() = testing::random_spectra(kChannels, kChannels * kLines, rng, 1.0);
    const LineMatrices j0 = testing::product(testing::inverse(plant.h), random_m);
    const Spectra r = testing::random_spectra(kChannels, kLines, rng);
    SpectralIteration it(r, j0, adaptive_settings());
    play(it, plant);
    const double e0 = it.error().norm();
    Eigen::VectorXd previous = it.error().colwise().norm().transpose();
    for (int k = 0; k < 15; ++k) {
      iterate_once(it, plant);
      const Eigen::VectorXd now = it.error().colwise().norm().transpose();
      for (Eigen::Index l = 0; l < kLines; ++l) {
        ASSERT_LE(now[l], previous[l] * (1.0 + 1e-12))
            << "seed " << seed << " k " << k << " l " << l;
      }
      previous = now;
    }
    EXPECT_LT(previous.norm(), 0.5 * e0) << "seed " << seed;
  }
}

TEST(IterateAdaptive, BroydenUpdateSatisfiesTheSecantCondition) {
  std::mt19937_64 rng(5);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const LineMatrices error = testing::random_near_identity(kChannels, kLines, rng, 0.6);
  const LineMatrices j0 = testing::product(testing::inverse(plant.h), error);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, j0, adaptive_settings());
  play(it, plant);
  for (int k = 0; k < 3; ++k) {
    const Spectra d_before = it.drive();
    const Spectra c_before = it.response();
    iterate_once(it, plant);
    const Spectra s = it.drive() - d_before;
    const Spectra y = it.response() - c_before;
    int updated = 0;
    for (Eigen::Index l = 0; l < kLines; ++l) {
      if (it.state().broyden[l] != BroydenOutcome::Updated) continue;
      ++updated;
      const Eigen::VectorXcd mapped = it.impedance()[l] * y.col(l);
      EXPECT_LT((mapped - s.col(l)).norm(), 1e-11 * s.col(l).norm()) << "k " << k << " l " << l;
    }
    EXPECT_EQ(updated, kLines);
  }
}

TEST(IterateAdaptive, DegenerateBroydenDenominatorLeavesTheImpedanceAlone) {
  std::mt19937_64 rng(6);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const LineMatrices error = testing::random_near_identity(kChannels, kLines, rng, 1.0);
  const LineMatrices j0 = testing::product(testing::inverse(plant.h), error);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  config::IterationConfig s = adaptive_settings();
  s.broyden_min_cos = 0.7;  // strict enough that part of the lines count as degenerate
  SpectralIteration it(r, j0, s);
  play(it, plant);
  const LineMatrices j_before = it.impedance();
  const Spectra d_before = it.drive();
  const Spectra c_before = it.response();
  iterate_once(it, plant);
  int skipped = 0;
  int updated = 0;
  for (Eigen::Index l = 0; l < kLines; ++l) {
    const Eigen::VectorXcd sl = it.drive().col(l) - d_before.col(l);
    const Eigen::VectorXcd jy = j_before[l] * (it.response().col(l) - c_before.col(l));
    const double cosine = std::abs(sl.dot(jy)) / (sl.norm() * jy.norm());
    if (it.state().broyden[l] == BroydenOutcome::SkippedDegenerate) {
      ++skipped;
      EXPECT_LT(cosine, 0.7);
      EXPECT_TRUE((it.impedance()[l]) == (j_before[l])) << "line " << l;
    } else {
      ASSERT_EQ(it.state().broyden[l], BroydenOutcome::Updated);
      ++updated;
      EXPECT_GE(cosine, 0.7);
    }
  }
  EXPECT_GT(skipped, 0);
  EXPECT_GT(updated, 0);
}

TEST(IterateAdaptive, GainIsClampedInPhaseToMaxAlpha) {
  std::mt19937_64 rng(7);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const cplx c = polar_deg(0.1, -40.0);  // ideal alpha_k = 1/c, |1/c| = 10 > max_alpha = 2
  LineMatrices j0 = testing::inverse(plant.h);
  j0.data() *= c;
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, j0, adaptive_settings());
  play(it, plant);
  const double e0 = it.error().norm();
  iterate_once(it, plant);
  const cplx expected = 2.0 * std::polar(1.0, -std::arg(c));
  for (Eigen::Index l = 0; l < kLines; ++l) {
    EXPECT_NEAR(std::abs(it.alpha()[l] - expected), 0.0, 1e-9);
    EXPECT_EQ(it.state().gain_source[l], GainSource::Clamped);
  }
  EXPECT_NEAR(it.error().norm(), std::abs(1.0 - expected * c) * e0, 1e-9);  // 0.8 e0
}

TEST(IterateAdaptive, LearningResponseAtTheNoiseLevelFallsBackToTheLearningGain) {
  std::mt19937_64 rng(8);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  plant.noise_rms = 1e-3;
  // The model error only matters on the upper half of the lines; the lower half is exact, so
  // there E_0 and the learning response are pure noise.
  LineMatrices j0 = testing::inverse(plant.h);
  for (Eigen::Index l = kLines / 2; l < kLines; ++l) j0[l] *= polar_deg(0.6, 60.0);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, j0, adaptive_settings(), plant.noise_floor());
  play(it, plant);
  play(it, plant);
  for (Eigen::Index l = 0; l < kLines; ++l) {
    if (l < kLines / 2) {
      EXPECT_EQ(it.state().gain_source[l], GainSource::NoiseFallback) << "line " << l;
      EXPECT_EQ(it.alpha()[l], cplx(0.2));
    } else {
      EXPECT_EQ(it.state().gain_source[l], GainSource::Measured) << "line " << l;
    }
  }
  play(it, plant);
  for (Eigen::Index l = 0; l < kLines / 2; ++l) {
    // The step was the learning step: a noise-sized y teaches J nothing.
    EXPECT_EQ(it.state().broyden[l], BroydenOutcome::SkippedNoise) << "line " << l;
  }
}

TEST(IterateAdaptive, LinesBelowTheNoiseFloorOrOutsideTheBandAreNotIterated) {
  std::mt19937_64 rng(9);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  plant.noise_rms = 1e-3;
  LineMatrices j0 = testing::inverse(plant.h);
  j0.data() *= polar_deg(0.7, 30.0);
  for (Eigen::Index l = 0; l < 10; ++l) j0[l].setZero();  // out of band
  Spectra r = testing::random_spectra(kChannels, kLines, rng);
  for (Eigen::Index l = 10; l < 30; ++l) r.col(l) *= 1e-3;  // reference within the noise
  SpectralIteration it(r, j0, adaptive_settings(), plant.noise_floor());
  const Spectra d0 = it.planned_drive();
  for (Eigen::Index l = 0; l < kLines; ++l) EXPECT_EQ(it.active()[l], l >= 30 ? 1 : 0);
  play(it, plant);
  for (int k = 0; k < 3; ++k) iterate_once(it, plant);
  for (Eigen::Index l = 0; l < 30; ++l) {
    EXPECT_TRUE((it.drive().col(l)) == (d0.col(l))) << "line " << l;
    EXPECT_EQ(it.alpha()[l], cplx(0.0));
  }
  EXPECT_TRUE(it.drive().col(0).isZero());
  EXPECT_GT((it.drive().rightCols(kLines - 30) - d0.rightCols(kLines - 30)).norm(), 0.0);
}

TEST(IterateAdaptive, FrozenLinesStopChanging) {
  std::mt19937_64 rng(10);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const LineMatrices error = testing::random_near_identity(kChannels, kLines, rng, 0.5);
  const LineMatrices j0 = testing::product(testing::inverse(plant.h), error);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  config::IterationConfig s = adaptive_settings();
  s.tolerance = 1e-2;
  SpectralIteration it(r, j0, s);
  play(it, plant);
  int ever_frozen = 0;
  for (int k = 0; k < 8; ++k) {
    const IterationState before = it.state();
    iterate_once(it, plant);
    const Spectra e = it.error();
    for (Eigen::Index l = 0; l < kLines; ++l) {
      if (before.frozen[l] != 0) {
        EXPECT_TRUE((it.drive().col(l)) == (before.drive.col(l))) << "line " << l;
        EXPECT_TRUE((it.impedance()[l]) == (before.impedance[l])) << "line " << l;
        EXPECT_EQ(it.alpha()[l], before.alpha[l]) << "line " << l;
        EXPECT_EQ(it.frozen()[l], 1);
      } else if (it.frozen()[l] != 0) {
        EXPECT_LT(e.col(l).norm(), s.tolerance * r.col(l).norm());
      } else {
        EXPECT_GE(e.col(l).norm(), s.tolerance * r.col(l).norm());
        EXPECT_FALSE((it.drive().col(l)) == (before.drive.col(l)));
      }
    }
    ever_frozen = static_cast<int>(it.frozen().cast<int>().sum());
  }
  EXPECT_GT(ever_frozen, 0);
  EXPECT_LT(ever_frozen, kLines);  // some still iterate: the test saw both kinds
}

TEST(IterateAdaptive, FiftyIterationsWithNoiseNeitherDivergeNorDrift) {
  std::mt19937_64 rng(11);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  plant.noise_rms = 1e-2;  // 40 dB below the reference, as on the rig (2e-3 g of 0.2 g RMS)
  // A model error of an identified FRF: H J0 = I + 0.15 G. The learning run resolves the gain
  // only down to a few times the noise (its step is alpha = 0.2 of the error); below that the
  // safeguards take over and must hold the error at the floor.
  const LineMatrices error = testing::random_near_identity(kChannels, kLines, rng, 0.15);
  const LineMatrices j0 = testing::product(testing::inverse(plant.h), error);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, j0, adaptive_settings(), plant.noise_floor());
  play(it, plant);
  const double floor = plant.noise_rms * std::sqrt(static_cast<double>(kChannels * kLines));
  const Spectra d_exact = testing::line_apply(testing::inverse(plant.h), r);
  std::vector<double> rmse;
  std::vector<double> drive_error;
  for (int k = 0; k < 50; ++k) {
    iterate_once(it, plant);
    rmse.push_back(it.error().norm() / floor);
    drive_error.push_back((it.drive() - d_exact).norm() / d_exact.norm());
  }
  EXPECT_GT(rmse.front(), 0.0);
  for (std::size_t k = 1; k < rmse.size(); ++k) {
    EXPECT_LT(rmse[k], 1.1 * rmse[0]) << "k " << k;  // never diverges
  }
  // With the fallback gain alpha and an accurate J the error obeys e_k+1 = (1 - alpha) e_k +
  // alpha n_k: it settles at sqrt(1 + alpha / (2 - alpha)) = 1.05 times one run's noise.
  for (std::size_t k = 30; k < rmse.size(); ++k) {
    EXPECT_GT(rmse[k], 0.9) << "k " << k;  // cannot beat one run's noise
    EXPECT_LT(rmse[k], 1.3) << "k " << k;  // settled at the floor
    EXPECT_LT(drive_error[k], 0.01) << "k " << k;
  }
  EXPECT_LT(drive_error.back(), 2.0 * drive_error[20] + 1e-3);  // no drift of the drive
  const double j_error = (it.impedance().data() - testing::inverse(plant.h).data()).norm() /
                         testing::inverse(plant.h).data().norm();
  EXPECT_LT(j_error, 1.0);  // the impedance stays bounded near the truth
}

TEST(IterateAdaptive, ScaledRunsStillNeverIncreaseTheError) {
  std::mt19937_64 rng(12);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const LineMatrices error = testing::random_near_identity(kChannels, kLines, rng, 0.5);
  const LineMatrices j0 = testing::product(testing::inverse(plant.h), error);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, j0, adaptive_settings());
  play(it, plant, 0.8);
  EXPECT_LT((it.drive() - 0.8 * testing::line_apply(j0, r)).norm(), 1e-14 * r.norm());
  Eigen::VectorXd previous = it.error().colwise().norm().transpose();
  for (int k = 0; k < 4; ++k) {
    play(it, plant, 0.9);  // learning drive scaled as a whole
    play(it, plant);
    const Eigen::VectorXd now = it.error().colwise().norm().transpose();
    for (Eigen::Index l = 0; l < kLines; ++l) ASSERT_LE(now[l], previous[l] * (1.0 + 1e-12));
    previous = now;
  }
}

TEST(IterateAdaptive, BadResponsesAreRejectedAndChangeNothing) {
  std::mt19937_64 rng(13);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, testing::inverse(plant.h), adaptive_settings());
  Spectra c = plant.respond(it.planned_drive());
  c(2, 17) = cplx(std::nan(""), 0.0);
  EXPECT_THROW(it.record_response(c), std::invalid_argument);
  EXPECT_THROW(it.record_response(Spectra::Zero(kChannels, kLines - 1)), std::invalid_argument);
  EXPECT_THROW(it.record_response(plant.respond(it.planned_drive()), 1.5), std::invalid_argument);
  EXPECT_EQ(it.table_runs(), 0);
  EXPECT_EQ(it.next_kind(), RunKind::Control);
  EXPECT_THROW(
      SpectralIteration(r, LineMatrices(kChannels, kChannels, kLines + 1), adaptive_settings()),
      std::invalid_argument);
}

}  // namespace
}  // namespace shake::control::iterate::iterate_adaptive_test

namespace shake::control::iterate::iterate_adaptive_test {
namespace {

// The kernels are specialised for 1..6 channels and bounded-dynamic above: both paths must give
// the closed-form result (one channel, and nine channels through the dynamic path).
TEST(IterateAdaptive, FixedAndDynamicChannelCountsAgreeWithTheClosedForm) {
  // 24: every channel a rig may have (four tables' six DOFs), the kernels' stack bound.
  for (const Eigen::Index n : {Eigen::Index{1}, Eigen::Index{9}, Eigen::Index{24}}) {
    std::mt19937_64 rng(40 + static_cast<std::uint64_t>(n));
    testing::LinearPlant plant{testing::random_near_identity(n, 50, rng, 0.3)};
    LineMatrices j0 = testing::inverse(plant.h);
    j0.data() *= std::polar(0.5, 150.0 * std::numbers::pi / 180.0);
    const Spectra r = testing::random_spectra(n, 50, rng);
    config::IterationConfig s;
    s.tolerance = 0.0;
    s.max_alpha = 2.5;
    SpectralIteration it(r, j0, s);
    it.record_response(plant.respond(it.planned_drive()));
    for (int k = 0; k < 2; ++k) {
      const Spectra d_before = it.drive();
      const Spectra c_before = it.response();
      it.record_response(plant.respond(it.planned_drive()));
      it.record_response(plant.respond(it.planned_drive()));
      for (Eigen::Index l = 0; l < 50; ++l) {
        if (it.state().broyden[l] != BroydenOutcome::Updated) continue;
        const Eigen::VectorXcd mapped =
            it.impedance()[l] * (it.response().col(l) - c_before.col(l));
        const Eigen::VectorXcd step = it.drive().col(l) - d_before.col(l);
        EXPECT_LT((mapped - step).norm(), 1e-11 * step.norm()) << "n " << n << " line " << l;
      }
    }
    EXPECT_LT(it.error().norm(), 1e-8 * r.norm()) << "n " << n;
  }
}

}  // namespace
}  // namespace shake::control::iterate::iterate_adaptive_test
