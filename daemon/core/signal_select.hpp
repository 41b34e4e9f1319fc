// Names of the live signals `monitor` can stream, resolved once to an index into a
// SampleRecord so that the fan-out does no string work per sample.
//
//   <actuator>.displacement (m)  .pressure (MPa, load)  .acceleration (g)  .valve (command)
//   <channel>.drive (m)  .feedback (m)  .response (g)  .error (drive - feedback, m)
//   supply_pressure (MPa)  servo_mode  run_index
// Pressures in MPa, as `status` gives them (the servo thread's record holds Pa).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "daemon/station/rig_session.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

struct SignalRef {
  enum class Kind : std::uint8_t {
    Displacement,
    Pressure,
    Acceleration,
    Valve,
    Drive,
    Feedback,
    Response,
    Error,
    Reference,  ///< the control run's reference acceleration (g), null outside one
    Supply,
    ServoMode,
    RunIndex
  };
  Kind kind = Kind::Supply;
  std::size_t index = 0;
  [[nodiscard]] double value(const SampleRecord& r) const;

  /// The most characters write_json() writes.
  static constexpr std::size_t kMaxJsonChars = 24;
  /// Writes the value as a JSON number into [first, first + kMaxJsonChars): a recorded float
  /// in its shortest form that reads back to the same float, servo_mode and run_index as
  /// integers, a non-finite value as null. Returns the end.
  char* write_json(const SampleRecord& r, char* first) const;
};

/// The reference of `name`, or an error naming it and what exists.
struct SignalLookup {
  std::optional<SignalRef> ref;
  std::string error;
};
SignalLookup find_signal(const config::RigConfig& rig, const std::string& name);

/// r.reference_g from `target`, the target of the run playing (RigSession::run_target): its row
/// at r.run_index when r belongs to that run, NaN otherwise (the telemetry thread, per record).
void fill_reference(SampleRecord& r, const RunTarget* target);

}  // namespace shake::daemon
