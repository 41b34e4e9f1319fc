#include "plant_sim/bearing_coupling.hpp"

namespace shake::plant {

namespace {
Eigen::Matrix<double, 3, 6> point_map(const Vec3& r) {
  Eigen::Matrix<double, 3, 6> t = Eigen::Matrix<double, 3, 6>::Zero();
  t.leftCols<3>().setIdentity();
  // -[r]x
  t(0, 4) = r.z(), t(0, 5) = -r.y();
  t(1, 3) = -r.z(), t(1, 5) = r.x();
  t(2, 3) = r.y(), t(2, 4) = -r.x();
  return t;
}
}  // namespace

SpecimenCoupling couple_bearings(const std::vector<BearingParams>& bearings, int tables) {
  SpecimenCoupling s;
  std::vector<TableCoupling> per(static_cast<std::size_t>(tables));
  std::vector<bool> used(static_cast<std::size_t>(tables), false);
  for (const BearingParams& br : bearings) {
    const auto ts = point_map(br.on_specimen), tp = point_map(br.on_platform);
    const Eigen::Matrix3d k = br.stiffness_npm.asDiagonal(), c = br.damping_nspm.asDiagonal();
    TableCoupling& t = per[static_cast<std::size_t>(br.table)];
    used[static_cast<std::size_t>(br.table)] = true;
    t.table = br.table;
    s.k_ss += ts.transpose() * k * ts;
    s.c_ss += ts.transpose() * c * ts;
    s.preload += ts.transpose() * br.preload_n;
    t.k_tt += tp.transpose() * k * tp;
    t.c_tt += tp.transpose() * c * tp;
    t.a += ts.transpose() * k * tp;
    t.b += ts.transpose() * c * tp;
    t.preload -= tp.transpose() * br.preload_n;
  }
  for (std::size_t i = 0; i < per.size(); ++i) {
    if (used[i]) s.tables.push_back(per[i]);
  }
  return s;
}

}  // namespace shake::plant
