#include "daemon/jobs/open_loop_verdict.hpp"

#include <cmath>

namespace shake::daemon {

OpenLoopVerdict judge_open_loop(const OpenLoopRecord& r, double fs_hz) {
  OpenLoopVerdict v;
  v.displacement_change_m = r.displacement_end_m - r.displacement_start_m;
  v.pressure_change_pa = r.pressure_end_pa - r.pressure_start_pa;
  const double seconds = static_cast<double>(r.end_tick - r.start_tick) / fs_hz;
  v.velocity_mps = seconds > 0 ? v.displacement_change_m / seconds : 0.0;
  const double dx = v.displacement_change_m;
  v.moved = dx >= kMovedM ? "extends" : dx <= -kMovedM ? "retracts" : "still";
  if (r.offset == 0.0) return v;
  const double sign = r.offset > 0 ? 1.0 : -1.0;
  const double along = sign * dx;
  const double pushed = sign * v.pressure_change_pa;
  if (std::abs(dx) >= kMovedM) {
    v.polarity = along > 0 ? "as commanded" : "inverted";
  } else if (std::abs(v.pressure_change_pa) >= kPressureChangedPa) {
    v.polarity = pushed > 0 ? "as commanded" : "inverted";
  } else {
    v.polarity = "unclear";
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
