#include "plant_sim/static_equilibrium.hpp"

#include <Eigen/Dense>

namespace shake::plant {

namespace {

Vec6 weight(const RigParams& p, int body) {
  Vec6 w = Vec6::Zero();
  w[2] = -p.bodies[static_cast<std::size_t>(body)].mass_kg * p.gravity_mps2;
  return w;
}

}  // namespace

void set_bearing_preloads(RigParams& p) {
  if (!p.has_specimen) return;
  Eigen::Matrix<double, 6, 6> k = Eigen::Matrix<double, 6, 6>::Zero();
  for (const BearingParams& b : p.bearings) {
    const auto t = point_map(b.on_specimen);
    k += t.transpose() * b.stiffness_npm.asDiagonal() * t;
  }
  const Vec6 sag = k.ldlt().solve(weight(p, p.specimen_body()));  // K q = W: sags under W
  for (BearingParams& b : p.bearings) {
    b.preload_n = -b.stiffness_npm.cwiseProduct(point_map(b.on_specimen) * sag);
  }
}

Eigen::VectorXd rest_actuator_forces(const RigParams& p) {
  Eigen::VectorXd forces = Eigen::VectorXd::Zero(p.actuator_count());
  for (int t = 0; t < p.tables; ++t) {
    Vec6 needed = -weight(p, t);
    for (const BearingParams& b : p.bearings) {
      if (b.table == t) needed += wrench_of(b.preload_n, b.on_platform);
    }
    std::vector<int> members;
    for (int i = 0; i < p.actuator_count(); ++i) {
      if (p.actuators[static_cast<std::size_t>(i)].table == t) members.push_back(i);
    }
    Eigen::MatrixXd j(static_cast<Eigen::Index>(members.size()), 6);
    for (std::size_t r = 0; r < members.size(); ++r) {
      j.row(static_cast<Eigen::Index>(r)) =
          p.actuators[static_cast<std::size_t>(members[r])].jacobian.transpose();
    }
    const Eigen::VectorXd f = j * (j.transpose() * j).ldlt().solve(needed);
    for (std::size_t r = 0; r < members.size(); ++r)
      forces[members[r]] = f[static_cast<Eigen::Index>(r)];
  }
  return forces;
}

Eigen::VectorXd rest_state(const RigParams& p, double mean_chamber_pa, double supply_pa) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.state_size());
  x[RigParams::supply_index()] = supply_pa;
  const Eigen::VectorXd forces = rest_actuator_forces(p);
  for (int i = 0; i < p.actuator_count(); ++i) {
    const Eigen::Index k = RigParams::actuator_index(i);
    const double half_dp =
        0.5 * forces[i] / p.actuators[static_cast<std::size_t>(i)].params.area_m2;
    x[k + 2] = mean_chamber_pa + half_dp;
    x[k + 3] = mean_chamber_pa - half_dp;
  }
  return x;
}

}  // namespace shake::plant
