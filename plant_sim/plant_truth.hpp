// The rig the simulator integrates: its file, with backend.sim.plant_scale applied. The
// controller never sees this copy; it reads the file's values (config/rig_config.hpp,
// PlantScaleConfig).
#pragma once

#include "config/rig_config.hpp"

namespace shake::plant {

/// `rig` with its friction, bulk modulus, specimen mass and valve bandwidth scaled as
/// backend.sim.plant_scale says (the accelerometers' gain is the sensor model's).
config::RigConfig simulated_truth(const config::RigConfig& rig);

}  // namespace shake::plant
