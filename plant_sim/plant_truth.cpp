#include "plant_sim/plant_truth.hpp"

namespace shake::plant {

config::RigConfig simulated_truth(const config::RigConfig& rig) {
  config::RigConfig truth = rig;
  const config::PlantScaleConfig& k = rig.backend.sim.plant_scale;
  truth.actuator.coulomb_friction_n *= k.friction;
  truth.actuator.viscous_friction_nspm *= k.friction;
  truth.hydraulics.bulk_modulus_pa *= k.bulk_modulus;
  truth.actuator.valve.natural_frequency_hz *= k.valve_bandwidth;
  if (truth.specimen) truth.specimen->mass_kg *= k.specimen_mass;
  return truth;
}

}  // namespace shake::plant
