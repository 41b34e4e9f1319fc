// What an open-loop valve offset (`valve`, commissioning) says about that actuator: did it
// move, and does a positive command extend it, as the wiring must.
//
// The table is redundant (8 actuators for 6 DOF): with every other valve at null, one
// actuator pushing against the others hardly moves, while its load pressure swings at once
// (positive load pressure pushes the piston out). With the servo off the table also drifts:
// it settles from the last offset and sags under the weight, by as much as a small offset
// moves it. So `valve` plays the offset and then its reversal, and what changed sign with the
// command is the valve's doing: half the difference of the two changes; half their sum is
// the drift. The load pressure decides when it changed clearly, the displacement when only
// that did; neither: no response (a stuck, unpowered or unconnected valve, or an offset too
// small to show).
#pragma once

#include <string>

#include "daemon/station/station_types.hpp"

namespace shake::daemon {

struct OpenLoopVerdict {
  double displacement_change_m = 0;  ///< the valve's doing (with a reversal: its half difference)
  double pressure_change_pa = 0;
  double drift_m = 0;  ///< with a reversal: what moved either way
  double drift_pa = 0;
  double velocity_mps = 0;  ///< mean over the offset (with 0: the drift at null)
  std::string moved;        ///< "extends", "retracts", "still"
  std::string polarity;     ///< "as commanded", "inverted", "unclear"; empty for offset 0
  std::string evidence;     ///< "load_pressure", "displacement", "none"; empty for offset 0
};

/// Below these the actuator counts as still and the pressure as unchanged.
inline constexpr double kMovedM = 1e-4;
inline constexpr double kPressureChangedPa = 0.5e6;

/// `reverse`: the same valve at the opposite offset right after (null: `forward` alone, as for
/// offset 0, the drift at null).
OpenLoopVerdict judge_open_loop(const OpenLoopRecord& forward, const OpenLoopRecord* reverse,
                                double fs_hz);

const char* open_loop_outcome_name(OpenLoopRecord::Outcome o);
/// "time", "force_fight", "load_pressure".
const char* open_loop_ended_name(OpenLoopRecord::Ended e);

}  // namespace shake::daemon
