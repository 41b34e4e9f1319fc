// What the daemon's worker threads run: one name per job, and what each means for the state.
#pragma once

#include <cstdint>

namespace shake::daemon {

enum class JobKind : std::uint8_t {
  HydraulicsOn,   ///< state pressurising
  HydraulicsOff,  ///< state depressurising (also after an abort, and what reset starts with)
  Reset,          ///< depressurises, then clears the fault once its cause is gone
  Identify,       ///< running / computing
  Play,           ///< running / computing
  Iterate,        ///< running / computing
  Campaign,       ///< running / computing
  LoadReference,  ///< file thread
  LoadFrf,        ///< file thread
  SaveFrf,        ///< file thread
  Valve,          ///< running: an open-loop valve offset (commissioning)
  Friction,       ///< running / computing: the friction triangles
};

/// The name status and events give a job ("hydraulics" for both directions).
constexpr const char* job_name(JobKind k) {
  switch (k) {
    case JobKind::HydraulicsOn:
    case JobKind::HydraulicsOff:
      return "hydraulics";
    case JobKind::Reset:
      return "reset";
    case JobKind::Identify:
      return "identify";
    case JobKind::Play:
      return "play";
    case JobKind::Iterate:
      return "iterate";
    case JobKind::Campaign:
      return "campaign";
    case JobKind::LoadReference:
      return "load-reference";
    case JobKind::LoadFrf:
      return "load-frf";
    case JobKind::SaveFrf:
      return "save-frf";
    case JobKind::Valve:
      return "valve";
    case JobKind::Friction:
      return "friction";
  }
  return "?";
}

/// Jobs that play table runs (the state is running or computing while they work).
constexpr bool plays_runs(JobKind k) {
  return k == JobKind::Identify || k == JobKind::Play || k == JobKind::Iterate ||
         k == JobKind::Campaign || k == JobKind::Friction;
}

}  // namespace shake::daemon
