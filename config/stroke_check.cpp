#include "config/stroke_check.hpp"

#include <cmath>

namespace shake::config {

std::vector<StrokeConflict> stroke_conflicts(const RigConfig& rig) {
  std::vector<StrokeConflict> out;
  const auto& d = rig.limits.displacement_m;
  for (int t = 0; t < static_cast<int>(rig.tables.size()); ++t) {
    const auto& table = rig.tables[static_cast<std::size_t>(t)];
    for (int a = 0; a < static_cast<int>(table.actuators.size()); ++a) {
      const auto& act = table.actuators[static_cast<std::size_t>(a)];
      const double along = std::abs(act.direction[0]) * d[0] + std::abs(act.direction[1]) * d[1] +
                           std::abs(act.direction[2]) * d[2];
      if (along > act.stroke_m / 2) out.push_back({t, a, act.stroke_m / 2, along});
    }
  }
  return out;
}

}  // namespace shake::config
