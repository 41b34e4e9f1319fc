#include "plant_sim/rigid_body.hpp"

namespace shake::plant {

RigidBodyParams RigidBodyParams::box(double mass_kg, const config::Vec3& size_m) {
  const double a = size_m[0], b = size_m[1], c = size_m[2];
  RigidBodyParams p;
  p.mass_kg = mass_kg;
  p.inertia_kgm2 =
      Vec3(mass_kg * (b * b + c * c), mass_kg * (a * a + c * c), mass_kg * (a * a + b * b)) / 12.0;
  return p;
}

Vec6 RigidBodyParams::inverse_mass() const {
  Vec6 inv;
  inv.head<3>().setConstant(1.0 / mass_kg);
  inv.tail<3>() = inertia_kgm2.cwiseInverse();
  return inv;
}

}  // namespace shake::plant
