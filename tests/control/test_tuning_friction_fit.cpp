// The friction fit against the closed form: a record made of known terms gives them back.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/tuning/friction_fit.hpp"

namespace shake::control {
namespace {

/// Steady samples of a triangle at `speeds` (both ways over +-10 mm), with the force of
/// a + b x + Fc sign(v) + c v plus white noise of `noise_n`.
struct Record {
  Eigen::VectorXd x, v, f;
};
Record triangle_record(const std::vector<double>& speeds, double a, double b, double fc, double c,
                       double noise_n) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, noise_n);
  std::vector<double> xs, vs;
  for (const double s : speeds) {
    for (const double dir : {1.0, -1.0}) {
      for (int k = 0; k < 400; ++k) {
        xs.push_back(-0.01 + 0.02 * k / 399.0);
        vs.push_back(dir * s);
      }
    }
  }
  Record r;
  const auto n = static_cast<Eigen::Index>(xs.size());
  r.x = Eigen::Map<Eigen::VectorXd>(xs.data(), n);
  r.v = Eigen::Map<Eigen::VectorXd>(vs.data(), n);
  r.f.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    r.f(i) = a + b * r.x(i) + fc * (r.v(i) > 0 ? 1.0 : -1.0) + c * r.v(i) + noise(rng);
  }
  return r;
}

TEST(FrictionFit, AKnownRecordGivesBackItsFourTermsExactly) {
  const Record r = triangle_record({0.01, 0.03}, 12500.0, -3.0e5, 480.0, 2200.0, 0.0);
  const FrictionFit fit = fit_friction(r.x, r.v, r.f);
  ASSERT_TRUE(fit.ok()) << fit.unfit;
  EXPECT_NEAR(fit.offset_n, 12500.0, 1e-6);
  EXPECT_NEAR(fit.stiffness_npm, -3.0e5, 1e-3);
  EXPECT_NEAR(fit.coulomb_n, 480.0, 1e-6);
  EXPECT_NEAR(fit.viscous_nspm, 2200.0, 1e-3);
  EXPECT_LT(fit.residual_rms_n, 1e-6);
  EXPECT_EQ(fit.samples, r.x.size());
}

TEST(FrictionFit, NoiseOnTheForceLeavesTheCoulombTermWithinItsStandardError) {
  // 1600 samples of 50 N noise: the sign column's standard error is 50 / sqrt(1600) ~ 1.3 N
  // before the viscous column takes its share.
  const Record r = triangle_record({0.01, 0.03}, 0.0, 0.0, 500.0, 2000.0, 50.0);
  const FrictionFit fit = fit_friction(r.x, r.v, r.f);
  ASSERT_TRUE(fit.ok()) << fit.unfit;
  EXPECT_NEAR(fit.coulomb_n, 500.0, 10.0);
  EXPECT_NEAR(fit.residual_rms_n, 50.0, 5.0);
}

TEST(FrictionFit, OneDirectionOrOneSpeedIsRefusedWithWhy) {
  Record r = triangle_record({0.01, 0.03}, 0.0, 0.0, 500.0, 2000.0, 0.0);
  const Eigen::VectorXd out = r.v.cwiseAbs();
  EXPECT_EQ(fit_friction(r.x, out, r.f).unfit, "samples in one direction only");
  const Record one = triangle_record({0.01}, 0.0, 0.0, 500.0, 2000.0, 0.0);
  EXPECT_NE(fit_friction(one.x, one.v, one.f).unfit.find("one speed only"), std::string::npos);
  const Eigen::VectorXd few = r.x.head(8);
  EXPECT_NE(fit_friction(few, r.v.head(8), r.f.head(8)).unfit.find("fewer than 16"),
            std::string::npos);
  EXPECT_FALSE(fit_friction(r.x, r.v.head(100), r.f).ok());
}

}  // namespace
}  // namespace shake::control
