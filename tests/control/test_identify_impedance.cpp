// The regularised inverse and the FRF interpolation onto a run's grid.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <random>

#include "control/identify/frf_interpolate.hpp"
#include "control/identify/impedance.hpp"

namespace identify_impedance_test {
namespace {

using namespace shake::control;

Eigen::MatrixXcd random_matrix(Eigen::Index r, Eigen::Index c, std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::MatrixXcd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = cplx(n(rng), n(rng));
  return m;
}

TEST(IdentifyImpedance, FullRankInverseInBandAndZeroOutside) {
  std::mt19937_64 rng(3);
  LineMatrices h(6, 6, 5);
  Eigen::VectorXd f(5);
  f << 0.0, 0.1, 5.0, 20.0, 30.0;
  for (Eigen::Index k = 0; k < 5; ++k) h[k] = random_matrix(6, 6, rng);
  const LineMatrices j = regularised_inverse(h, 1e-6, {0.1, 20.0}, f);
  for (const Eigen::Index k : {1, 2, 3}) {
    EXPECT_LT((j[k] * h[k] - Eigen::MatrixXcd::Identity(6, 6)).norm(), 1e-9) << "line " << k;
  }
  EXPECT_EQ(j[0].norm(), 0.0);
  EXPECT_EQ(j[4].norm(), 0.0);
}

TEST(IdentifyImpedance, RankDeficientHGivesABoundedPseudoInverse) {
  std::mt19937_64 rng(4);
  LineMatrices h(6, 6, 1);
  // Rank 5, plus a 1e-9 perturbation that a plain inverse would blow up to 1e9.
  h[0] = random_matrix(6, 5, rng) * random_matrix(5, 6, rng) + 1e-9 * random_matrix(6, 6, rng);
  Eigen::VectorXd f(1);
  f << 5.0;
  const double rcond = 1e-3;
  const LineMatrices j = regularised_inverse(h, rcond, {0.1, 20.0}, f);
  const Eigen::MatrixXcd H = h[0], J = j[0];
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(H);
  EXPECT_TRUE(J.allFinite());
  EXPECT_LE(J.operatorNorm(), 1.0 / (rcond * svd.singularValues()[0]) + 1e-9);
  // Moore-Penrose on the kept subspace: H J H = H (up to the discarded 1e-9), J H J = J.
  EXPECT_LT((H * J * H - H).norm(), 1e-7 * H.norm());
  EXPECT_LT((J * H * J - J).norm(), 1e-7 * J.norm());
  // J H is the projector onto the 5 kept directions.
  EXPECT_NEAR((J * H).trace().real(), 5.0, 1e-6);
}

TEST(IdentifyInterpolate, LinearInFrequencyIsReproducedExactlyOnTheRunGrid) {
  Frf frf;
  frf.outputs = frf.inputs = {"X1", "Y1"};
  frf.fs_hz = 1000.0;
  frf.segment = 64;
  frf.f_hz.resize(33);
  frf.h = LineMatrices(2, 2, 33);
  frf.coherence = Eigen::MatrixXd::Ones(2, 33);
  const auto model = [](double f) {
    Eigen::MatrixXcd m(2, 2);
    m << cplx(1.0 + f, -2.0 * f), cplx(0.5, f), cplx(-f, 0.1), cplx(3.0, 0.01 * f);
    return m;
  };
  for (Eigen::Index k = 0; k < 33; ++k) {
    frf.f_hz[k] = line_frequency_hz(k, 64, 1000.0);
    frf.h[k] = model(frf.f_hz[k]);
  }
  const LineMatrices run = interpolate_frf(frf, 1000, 1000.0);
  ASSERT_EQ(run.lines(), 501);
  for (const Eigen::Index l : {0, 7, 123, 499, 500}) {
    EXPECT_LT((run[l] - model(static_cast<double>(l))).norm(), 1e-9) << "line " << l;
  }
  EXPECT_EQ(interpolate_coherence(frf, 1000, 1000.0).cols(), 501);
}

}  // namespace
}  // namespace identify_impedance_test
