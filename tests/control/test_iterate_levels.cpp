// Level-up (campaign --levels): what SpectralIteration::carry_from hands from one level of the
// reference to the next, on linear MIMO models with closed-form behaviour.
#include <gtest/gtest.h>

#include <stdexcept>

#include "control/iterate/spectral_iteration.hpp"
#include "test_iterate_plant.hpp"

namespace shake::control::iterate::iterate_levels_test {
namespace {

using testing::LinearPlant;

constexpr Eigen::Index kChannels = 6;
constexpr Eigen::Index kLines = 240;
constexpr Eigen::Index kBand = 12;  // the smallest band (2 n lines): no line spacing given

config::IterationConfig settings(config::IterationMethod method) {
  config::IterationConfig s;
  s.method = method;
  s.tolerance = 0.0;
  s.gain = 0.5;
  return s;
}

/// One model error per band of kBand lines times `h0`: the plant the band fit assumes.
LineMatrices banded(const LineMatrices& h0, std::mt19937_64& rng, double spread) {
  const LineMatrices per_band =
      testing::random_near_identity(kChannels, kLines / kBand, rng, spread);
  LineMatrices g(kChannels, kChannels, kLines);
  for (Eigen::Index l = 0; l < kLines; ++l) g[l] = per_band[l / kBand];
  return testing::product(g, h0);
}

double relative_error(const SpectralIteration& it) {
  return it.error().norm() / it.reference().norm();
}

void play(SpectralIteration& it, LinearPlant& plant, int runs) {
  for (int k = 0; k < runs; ++k) it.record_response(plant.respond(it.planned_drive()));
}

struct Rig {
  LineMatrices h0, j0;
  Spectra r;
};

Rig make_rig(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Rig rig;
  rig.h0 = testing::random_near_identity(kChannels, kLines, rng, 0.3);
  rig.j0 = testing::inverse(rig.h0);
  rig.r = testing::random_spectra(kChannels, kLines, rng);
  return rig;
}

TEST(IterateLevels, SecantOnALinearRigIsDoneBeforeItReachesFullLevel) {
  // At a quarter level two runs give one secant pair per band, which measures the model error
  // exactly; carried up with the drive (times 4), the full level's first run is already R.
  const Rig rig = make_rig(11);
  std::mt19937_64 rng(12);
  LinearPlant plant{banded(rig.h0, rng, 0.5)};
  const auto s = settings(config::IterationMethod::Secant);
  SpectralIteration quarter(0.25 * rig.r, rig.j0, s);
  play(quarter, plant, 2);
  SpectralIteration full(rig.r, rig.j0, s);
  SpectralIteration fresh(rig.r, rig.j0, s);
  full.carry_from(quarter, 4.0);
  play(full, plant, 1);
  play(fresh, plant, 1);
  EXPECT_GT(relative_error(fresh), 0.1);  // D0 on a 50 % model error
  EXPECT_LT(relative_error(full), 1e-6);  // the fit's ridge keeps it from exact
  EXPECT_EQ(full.table_runs(), 1);        // the level counts its own runs
}

TEST(IterateLevels, OnANonlinearRigTheCarriedModelStillBeatsAFreshStart) {
  // The rig's model error at full level is the quarter level's changed by up to 10 % (the
  // drive does not simply scale): the carried drive misses by about that much, and the first
  // step, taken with the carried model, removes most of it. A fresh start at full level needs
  // more runs for the same.
  const Rig rig = make_rig(21);
  std::mt19937_64 rng(22);
  const LineMatrices low = banded(rig.h0, rng, 0.5);
  const LineMatrices change = testing::random_near_identity(kChannels, kLines / kBand, rng, 0.1);
  LineMatrices high_h(kChannels, kChannels, kLines);
  for (Eigen::Index l = 0; l < kLines; ++l) high_h[l] = change[l / kBand] * low[l];
  LinearPlant quiet{low}, loud{high_h};
  const auto s = settings(config::IterationMethod::Secant);
  SpectralIteration quarter(0.25 * rig.r, rig.j0, s);
  play(quarter, quiet, 2);
  SpectralIteration carried(rig.r, rig.j0, s);
  carried.carry_from(quarter, 4.0);
  SpectralIteration fresh(rig.r, rig.j0, s);
  play(carried, loud, 1);
  const double first = relative_error(carried);
  EXPECT_GT(first, 1e-3);  // the rig changed: the carried drive is not exact
  EXPECT_LT(first, 0.3);   // measured 0.23
  play(carried, loud, 1);
  EXPECT_LT(relative_error(carried), 0.3 * first);  // measured 0.23 of it
  play(fresh, loud, 2);
  EXPECT_LT(relative_error(carried), 0.2 * relative_error(fresh));
}

TEST(IterateLevels, TraditionalCarriesItsNextDriveAndAdaptiveItsImpedance) {
  const Rig rig = make_rig(31);
  std::mt19937_64 rng(32);
  LinearPlant plant{banded(rig.h0, rng, 0.3)};
  const auto t = settings(config::IterationMethod::Traditional);
  SpectralIteration low(0.5 * rig.r, rig.j0, t);
  play(low, plant, 2);
  SpectralIteration high(rig.r, rig.j0, t);
  high.carry_from(low, 2.0);
  EXPECT_LT((high.planned_drive() - 2.0 * low.planned_drive()).norm(),
            1e-12 * high.planned_drive().norm());

  const auto a = settings(config::IterationMethod::Adaptive);
  SpectralIteration alow(0.5 * rig.r, rig.j0, a);
  play(alow, plant, 3);  // control, learning, control: J_1 learnt, a learning run planned next
  ASSERT_EQ(alow.next_kind(), RunKind::Learning);
  SpectralIteration ahigh(rig.r, rig.j0, a);
  ahigh.carry_from(alow, 2.0);
  EXPECT_EQ(ahigh.next_kind(), RunKind::Control);  // the level starts with a control run
  EXPECT_LT((ahigh.planned_drive() - 2.0 * alow.drive()).norm(), 1e-12 * alow.drive().norm());
  EXPECT_LT((ahigh.impedance().data() - alow.impedance().data()).norm(), 1e-15);
  EXPECT_GT((ahigh.impedance().data() - rig.j0.data()).norm(), 1e-3);  // Broyden moved it
}

TEST(IterateLevels, RefusesWhatCannotBeCarried) {
  const Rig rig = make_rig(41);
  std::mt19937_64 rng(42);
  LinearPlant plant{banded(rig.h0, rng, 0.3)};
  SpectralIteration low(0.5 * rig.r, rig.j0, settings(config::IterationMethod::Secant));
  play(low, plant, 1);
  SpectralIteration other(rig.r, rig.j0, settings(config::IterationMethod::Traditional));
  EXPECT_THROW(other.carry_from(low, 2.0), std::invalid_argument);
  SpectralIteration high(rig.r, rig.j0, settings(config::IterationMethod::Secant));
  EXPECT_THROW(high.carry_from(low, 0.0), std::invalid_argument);
  play(high, plant, 1);
  EXPECT_THROW(high.carry_from(low, 2.0), std::invalid_argument);  // not fresh
}

}  // namespace
}  // namespace shake::control::iterate::iterate_levels_test
