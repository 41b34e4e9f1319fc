// Line-of-action geometry of an actuator on a platform (small rotations).
//
// The rods are taken as long with swivels at both ends, so the line of action d stays fixed
// while the platform moves by millimetres and milliradians. The actuator elongation is then
//     l = d . (t + theta x p) = [d^T, (p x d)^T] q = J q
// with p the attachment point from the platform COM. The same row maps the actuator force F
// (along d) to the platform wrench J^T F, and the platform acceleration to the acceleration
// along the axis that an accelerometer aligned with the actuator measures.
#pragma once

#include "plant_sim/rigid_body.hpp"

namespace shake::plant {

inline Vec6 jacobian_row(const Vec3& position, const Vec3& direction) {
  Vec6 j;
  j.head<3>() = direction;
  j.tail<3>() = position.cross(direction);
  return j;
}

}  // namespace shake::plant
