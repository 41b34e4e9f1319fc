#include "daemon/jobs/open_loop_verdict.hpp"

#include <cmath>

namespace shake::daemon {

OpenLoopVerdict judge_open_loop(const OpenLoopRecord& forward, const OpenLoopRecord* reverse,
                                double fs_hz) {
  OpenLoopVerdict v;
  const double dx_f = forward.displacement_end_m - forward.displacement_start_m;
  const double dp_f = forward.pressure_end_pa - forward.pressure_start_pa;
  v.displacement_change_m = dx_f;
  v.pressure_change_pa = dp_f;
  if (reverse != nullptr) {
    // What the valve did is what changes sign with the command; the drift does not.
    const double dx_r = reverse->displacement_end_m - reverse->displacement_start_m;
    const double dp_r = reverse->pressure_end_pa - reverse->pressure_start_pa;
    v.displacement_change_m = 0.5 * (dx_f - dx_r);
    v.pressure_change_pa = 0.5 * (dp_f - dp_r);
    v.drift_m = 0.5 * (dx_f + dx_r);
    v.drift_pa = 0.5 * (dp_f + dp_r);
  }
  const double seconds = static_cast<double>(forward.end_tick - forward.start_tick) / fs_hz;
  v.velocity_mps = seconds > 0 ? v.displacement_change_m / seconds : 0.0;
  const double dx = v.displacement_change_m;
  v.moved = dx >= kMovedM ? "extends" : dx <= -kMovedM ? "retracts" : "still";
  if (forward.offset == 0.0) return v;
  const double sign = forward.offset > 0 ? 1.0 : -1.0;
  if (std::abs(v.pressure_change_pa) >= kPressureChangedPa) {
    v.polarity = sign * v.pressure_change_pa > 0 ? "as commanded" : "inverted";
    v.evidence = "load_pressure";
  } else if (std::abs(dx) >= kMovedM) {
    v.polarity = sign * dx > 0 ? "as commanded" : "inverted";
    v.evidence = "displacement";
  } else {
    v.polarity = "unclear";
    v.evidence = "none";
  }
  return v;
}

const char* open_loop_outcome_name(OpenLoopRecord::Outcome o) {
  using O = OpenLoopRecord::Outcome;
  switch (o) {
    case O::Pending:
      return "unfinished";
    case O::Completed:
      return "completed";
    case O::Stopped:
      return "stopped";
    case O::Aborted:
      return "aborted";
    case O::Faulted:
      return "faulted";
    case O::Refused:
      return "refused";
  }
  return "?";
}

const char* open_loop_ended_name(OpenLoopRecord::Ended e) {
  using E = OpenLoopRecord::Ended;
  switch (e) {
    case E::Time:
      return "time";
    case E::ForceFight:
      return "force_fight";
    case E::LoadPressure:
      return "load_pressure";
  }
  return "?";
}

}  // namespace shake::daemon
