// Traditional offline iteration D_k+1 = D_k + alpha J0 E_k on linear MIMO models.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/iterate/spectral_iteration.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate::iterate_traditional_test {
namespace {

using testing::LinearPlant;

constexpr Eigen::Index kChannels = 6;
constexpr Eigen::Index kLines = 150;

config::IterationConfig traditional_settings(double alpha) {
  config::IterationConfig s;
  s.method = config::IterationMethod::Traditional;
  s.gain = alpha;
  s.tolerance = 0.0;
  return s;
}

void play(SpectralIteration& it, LinearPlant& plant) {
  ASSERT_EQ(it.next_kind(), RunKind::Control);  // the traditional method never learns
  it.record_response(plant.respond(it.planned_drive()));
}

TEST(IterateTraditional, FirstDriveIsTheImpedanceTimesTheReference) {
  std::mt19937_64 rng(21);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const LineMatrices j0 = testing::inverse(plant.h);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  SpectralIteration it(r, j0, traditional_settings(0.5));
  EXPECT_LT((it.planned_drive() - testing::line_apply(j0, r)).norm(), 1e-14 * r.norm());
}

TEST(IterateTraditional, AccurateModelShrinksTheErrorByOneMinusAlphaPerRun) {
  std::mt19937_64 rng(22);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  plant.disturbance = testing::random_spectra(kChannels, kLines, rng, 0.3);
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  for (const double alpha : {0.2, 0.7, 1.0}) {
    SpectralIteration it(r, testing::inverse(plant.h), traditional_settings(alpha));
    play(it, plant);
    double e = it.error().norm();
    for (int k = 1; k <= 5; ++k) {
      play(it, plant);
      // E_k+1 = (I - alpha H J0) E_k = (1 - alpha) E_k
      EXPECT_NEAR(it.error().norm(), (1.0 - alpha) * e, 1e-10 * r.norm()) << alpha << " " << k;
      e = it.error().norm();
      EXPECT_EQ(it.iteration(), k + 1);
      EXPECT_EQ(it.alpha()[3], cplx(alpha));
    }
  }
}

TEST(IterateTraditional, PhaseErrorOf150DegreesDivergesForEveryPositiveAlpha) {
  std::mt19937_64 rng(23);
  LinearPlant plant{testing::random_near_identity(kChannels, kLines, rng, 0.3)};
  const cplx c = std::polar(0.5, 150.0 * std::numbers::pi / 180.0);  // H J0 = c I
  LineMatrices j0 = testing::inverse(plant.h);
  j0.data() *= c;
  const Spectra r = testing::random_spectra(kChannels, kLines, rng);
  for (const double alpha : {0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0}) {
    SpectralIteration it(r, j0, traditional_settings(alpha));
    play(it, plant);
    const double e0 = it.error().norm();
    const double growth = std::abs(1.0 - alpha * c);  // > 1 for every alpha > 0 (cos 150 < 0)
    ASSERT_GT(growth, 1.0);
    double e = e0;
    for (int k = 0; k < 10; ++k) {
      play(it, plant);
      EXPECT_NEAR(it.error().norm() / e, growth, 1e-10) << "alpha " << alpha;
      EXPECT_GT(it.error().norm(), e) << "alpha " << alpha;
      e = it.error().norm();
    }
    EXPECT_GT(e, std::pow(growth, 10) * e0 * (1 - 1e-9));
  }
}

}  // namespace
}  // namespace shake::control::iterate::iterate_traditional_test
