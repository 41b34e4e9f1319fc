// The specimen on its bearings, platforms held: free vibration at the modal frequencies that its
// mass, inertia and bearing stiffness/damping give in closed form.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <vector>

#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"

namespace shake::plant::specimen_modes_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct FreeVibration {
  std::vector<double> x, z;  // specimen COM translation
};

FreeVibration release(const config::RigConfig& rig, const Vec6& offset, double seconds) {
  Plant plant(rig, {.initial_supply_pa = 25e6, .hold_platforms = true});
  plant.set_supply_target(25e6);
  Eigen::VectorXd x = plant.state();
  x.segment<6>(plant.params().body_index(2)) += offset;
  plant.set_state(x);
  const std::vector<double> null(16, 0.0);
  FreeVibration out;
  for (int k = 0; k < static_cast<int>(seconds / plant.tick_s()); ++k) {
    plant.step(null);
    out.x.push_back(plant.pose(2)[0]);
    out.z.push_back(plant.pose(2)[2]);
  }
  return out;
}

// Lowest damped frequency of M q'' + C q' + K q = 0, from the eigenvalues of its state matrix.
double damped_frequency(const Eigen::MatrixXd& m, const Eigen::MatrixXd& c,
                        const Eigen::MatrixXd& k) {
  const Eigen::Index n = m.rows();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  a.topRightCorner(n, n).setIdentity();
  a.bottomLeftCorner(n, n) = -m.inverse() * k;
  a.bottomRightCorner(n, n) = -m.inverse() * c;
  const Eigen::VectorXcd ev = a.eigenvalues();
  double lowest = 1e300;
  for (const auto& l : ev) {
    if (l.imag() > 0) lowest = std::min(lowest, l.imag() / kTwoPi);
  }
  return lowest;
}

TEST(SpecimenModes, VerticalModeIsSqrtOfBearingStiffnessOverMass) {
  const config::RigConfig rig = test::shipped_rig("sim.yaml");
  const auto& s = *rig.specimen;
  double k = 0, c = 0;  // 4 bearings on each table, in parallel
  for (std::size_t t = 0; t < rig.tables.size(); ++t) {
    k += 4 * s.bearings_of(t).stiffness_npm[2];
    c += 4 * s.bearings_of(t).damping_nspm[2];
  }
  const double fn = std::sqrt(k / s.mass_kg) / kTwoPi;
  const double zeta = c / (2.0 * std::sqrt(k * s.mass_kg));
  const double fd = fn * std::sqrt(1.0 - zeta * zeta);
  Vec6 offset = Vec6::Zero();
  offset[2] = 1e-3;
  const FreeVibration v = release(rig, offset, 0.5);
  EXPECT_NEAR(test::zero_crossing_frequency(v.z, 1e-3), fd, 0.01 * fd) << "fn " << fn;
  // The amplitude decays by exp(-zeta wn t): check the damping too.
  const double t = 0.25;
  double peak_late = 0;
  for (std::size_t i = 250; i < 290; ++i) peak_late = std::max(peak_late, std::abs(v.z[i]));
  EXPECT_NEAR(peak_late / 1e-3, std::exp(-zeta * kTwoPi * fn * t), 0.1);
}

TEST(SpecimenModes, HorizontalModeCouplesWithPitchThroughTheBearingHeight) {
  // Bearings sit (com_height - top) below the COM, so x and pitch form a 2-DOF system:
  //   K = [[sum kx, sum kx rz], [sum kx rz, sum kx rz^2 + sum kz rx^2]],  M = diag(m, Iyy).
  const config::RigConfig rig = test::shipped_rig("sim.yaml");
  const auto& s = *rig.specimen;
  const double rz = 0.5 * rig.tables[0].platform.size_m[2] - s.com_height_m;
  const double iyy = s.mass_kg * (s.size_m[0] * s.size_m[0] + s.size_m[2] * s.size_m[2]) / 12.0;
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(2, 2), c = Eigen::MatrixXd::Zero(2, 2);
  double kx_total = 0;
  for (std::size_t ti = 0; ti < rig.tables.size(); ++ti) {
    const auto& t = rig.tables[ti];
    const config::BearingSetConfig set = s.bearings_of(ti);
    kx_total += 4 * set.stiffness_npm[0];
    for (const double dx : {0.5 * s.bearing_footprint_m[0], -0.5 * s.bearing_footprint_m[0]}) {
      const double rx = t.origin_m[0] + dx;  // the specimen COM is at x = 0
      for (int side = 0; side < 2; ++side) {
        for (auto [m, kc] : {std::pair{&k, 0}, std::pair{&c, 1}}) {
          const double hx = kc == 0 ? set.stiffness_npm[0] : set.damping_nspm[0];
          const double hz = kc == 0 ? set.stiffness_npm[2] : set.damping_nspm[2];
          (*m)(0, 0) += hx;
          (*m)(0, 1) += hx * rz;
          (*m)(1, 0) += hx * rz;
          (*m)(1, 1) += hx * rz * rz + hz * rx * rx;
        }
      }
    }
  }
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2, 2);
  m(0, 0) = s.mass_kg;
  m(1, 1) = iyy;
  const double fd = damped_frequency(m, c, k);
  // Start in the undamped mode shape of the lower mode so that it alone rings.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(k, m);
  const Eigen::Vector2d shape = modes.eigenvectors().col(0) / modes.eigenvectors()(0, 0);
  Vec6 offset = Vec6::Zero();
  offset[0] = 1e-3;
  offset[4] = 1e-3 * shape[1];
  const FreeVibration v = release(rig, offset, 0.5);
  EXPECT_NEAR(test::zero_crossing_frequency(v.x, 1e-3), fd, 0.01 * fd);
  EXPECT_GT(fd, 1.0);  // inside the 0.1-20 Hz band (elastomeric bearings)
  EXPECT_LT(fd, 20.0);
  EXPECT_LT(fd,
            std::sqrt(kx_total / s.mass_kg) / kTwoPi);  // pitch softens it
}

}  // namespace
}  // namespace shake::plant::specimen_modes_test
