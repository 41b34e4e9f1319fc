#include "plant_sim/bearing_coupling.hpp"

namespace shake::plant {


SpecimenCoupling couple_bearings(const std::vector<BearingParams>& bearings, int tables,
                                 const DeckModes* deck) {
  SpecimenCoupling s;
  const int n = deck != nullptr ? deck->count() : 0;
  s.modes = n;
  s.k_ee = ModalMat::Zero(n, n);
  s.c_ee = s.k_ee;
  s.k_es = ModalBy6::Zero(n, 6);
  s.c_es = s.k_es;
  if (deck != nullptr) {
    s.omega2 = deck->omega_rps.cwiseAbs2();
    s.two_zeta_omega = 2.0 * deck->zeta.cwiseProduct(deck->omega_rps);
  }
  std::vector<TableCoupling> per(static_cast<std::size_t>(tables));
  for (TableCoupling& t : per) {
    t.k_et = ModalBy6::Zero(n, 6);
    t.c_et = t.k_et;
  }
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
    if (n > 0) {
      const PointModes& psi = br.modal;
      s.k_ee += psi.transpose() * k * psi;
      s.c_ee += psi.transpose() * c * psi;
      s.k_es += psi.transpose() * k * ts;
      s.c_es += psi.transpose() * c * ts;
      t.k_et += psi.transpose() * k * tp;
      t.c_et += psi.transpose() * c * tp;
    }
  }
  for (std::size_t i = 0; i < per.size(); ++i) {
    if (used[i]) s.tables.push_back(per[i]);
  }
  return s;
}

}  // namespace shake::plant
