// A rigid body with small rotations: 6 generalised coordinates q = [t; theta] about its COM.
//
//     M q'' = w,   M = diag(m, m, m, Ixx, Iyy, Izz)
// t is the COM translation, theta the small rotation vector (roll, pitch, yaw) in the fixed
// global axes; w = [F; tau] is the wrench about the COM. The principal axes are the global axes
// (boxes aligned with the rig). Gyroscopic and centripetal terms are of second order in the
// rotation rates (< 1e-3 of the inertial terms for the rig's 0.02 rad limits) and are left out.
// A point at offset p from the COM moves by u = t + theta x p, so a force F at p contributes
// the wrench [F; p x F].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include "config/rig_config.hpp"

namespace shake::plant {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct RigidBodyParams {
  double mass_kg = 0;
  Vec3 inertia_kgm2 = Vec3::Zero();  ///< principal moments Ixx, Iyy, Izz

  /// Uniform box of the given edge lengths (x, y, z).
  static RigidBodyParams box(double mass_kg, const config::Vec3& size_m);
  /// diag(M)^-1 as a 6-vector.
  [[nodiscard]] Vec6 inverse_mass() const;
};

inline Vec3 to_eigen(const config::Vec3& v) {
  return {v[0], v[1], v[2]};
}

/// Displacement (or velocity) of the point at `offset` for the body motion `q` (or `v`).
template <class Q>
inline Vec3 point_motion(const Eigen::MatrixBase<Q>& q, const Vec3& offset) {
  return q.template head<3>() + q.template tail<3>().cross(offset);
}

/// point_motion as a matrix: the 3 x 6 map [I, -[offset]x] from the body's motion to the
/// point's (its transpose maps a force at the point to the wrench about the COM).
inline Eigen::Matrix<double, 3, 6> point_map(const Vec3& offset) {
  Eigen::Matrix<double, 3, 6> t = Eigen::Matrix<double, 3, 6>::Zero();
  t.leftCols<3>().setIdentity();
  t(0, 4) = offset.z(), t(0, 5) = -offset.y();
  t(1, 3) = -offset.z(), t(1, 5) = offset.x();
  t(2, 3) = offset.y(), t(2, 4) = -offset.x();
  return t;
}

/// Wrench about the COM of force `f` applied at `offset`.
inline Vec6 wrench_of(const Vec3& f, const Vec3& offset) {
  Vec6 w;
  w.head<3>() = f;
  w.tail<3>() = offset.cross(f);
  return w;
}

}  // namespace shake::plant
