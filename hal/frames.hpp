// The frames that cross the HAL every servo tick, in engineering units.
//
// Sized at compile time (kMaxActuators) so that the real-time loop never allocates; `actuators`
// says how many leading entries are valid. SensorFrame: displacement is the LVDT reading of
// the piston from mid-stroke (m), pressure the differential pA - pB (Pa), acceleration the
// accelerometer along the actuator axis (g, gravity removed by the conditioning unit), supply
// the measured supply pressure (Pa; NaN where the rig has no supply transducer). Two digital
// inputs of the rig's interlock chain: the e-stop (true while pressed: the servo thread trips
// within the tick) and the power unit's pressure-OK contact (true while closed); a backend
// that does not wire them leaves them at their defaults (not pressed, OK).
// CommandFrame: normalised valve commands, -1..1 = full spool opening either way.
#pragma once

#include <array>
#include <cstdint>

#include "config/rig_config.hpp"

namespace shake::hal {

inline constexpr int kMaxActuators = config::kMaxRigActuators;

struct SensorFrame {
  std::uint64_t tick = 0;
  double time_s = 0;
  int actuators = 0;                                   // valid entries below
  std::array<double, kMaxActuators> displacement_m{};  // LVDT, piston from centre
  std::array<double, kMaxActuators> pressure_pa{};     // differential pA - pB
  std::array<double, kMaxActuators> acceleration_g{};  // along the actuator axis
  double supply_pressure_pa = 0;                       // measured supply
  bool estop_active = false;                           // e-stop pressed
  bool supply_ok = true;                               // power unit's pressure-OK contact
};

struct CommandFrame {
  int actuators = 0;
  std::array<double, kMaxActuators> valve{};  // -1..1
};

}  // namespace shake::hal
