// What an open-loop valve offset (`valve`, commissioning) says about that actuator: did it
// move, and does a positive command extend it, as the wiring must.
//
// The table is redundant (8 actuators for 6 DOF): with every other valve at null, one
// actuator pushing against the others may hardly move, while its load pressure swings. So
// polarity is read from the displacement when it moved enough, else from the load pressure
// (positive load pressure pushes the piston out).
#pragma once

#include <string>

#include "daemon/station/station_types.hpp"

namespace shake::daemon {

struct OpenLoopVerdict {
  double displacement_change_m = 0;
  double pressure_change_pa = 0;
  double velocity_mps = 0;  ///< mean over the offset (with 0: the drift at null)
  std::string moved;        ///< "extends", "retracts", "still"
  std::string polarity;     ///< "as commanded", "inverted", "unclear"; empty for offset 0
};

/// Below these the actuator counts as still and the pressure as unchanged.
inline constexpr double kMovedM = 1e-4;
inline constexpr double kPressureChangedPa = 0.1e6;

OpenLoopVerdict judge_open_loop(const OpenLoopRecord& r, double fs_hz);

const char* open_loop_outcome_name(OpenLoopRecord::Outcome o);
/// "time", "force_fight", "load_pressure".
const char* open_loop_ended_name(OpenLoopRecord::Ended e);

}  // namespace shake::daemon
