// Names of the live signals `monitor` can stream, resolved once to an index into a
// SampleRecord so that the fan-out does no string work per sample.
//
//   <actuator>.displacement (m)  .pressure (MPa, load)  .acceleration (g)  .valve (command)
//   <channel>.drive (m)  .feedback (m)  .response (g)  .error (drive - feedback, m);
//   a rotation's channel in rad, rad and rad/s^2 (config::channel_unit)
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
  /// `target`: the run playing (RigSession::run_target), read for Kind::Reference only; the
  /// reference is looked up here rather than copied into every record of the servo's ring.
  [[nodiscard]] double value(const SampleRecord& r, const RunTarget* target = nullptr) const;

  /// The most characters write_json() writes.
  static constexpr std::size_t kMaxJsonChars = 24;
  /// Writes the value as a JSON number into [first, first + kMaxJsonChars): a recorded float
  /// in its shortest form that reads back to the same float, servo_mode and run_index as
  /// integers, a non-finite value as null. Returns the end.
  char* write_json(const SampleRecord& r, const RunTarget* target, char* first) const;
};

/// The reference of `name`, or an error naming it and what exists.
struct SignalLookup {
  std::optional<SignalRef> ref;
  std::string error;
};
SignalLookup find_signal(const config::RigConfig& rig, const std::string& name);

/// Channel `channel`'s reference at r: the row r.run_index of `target` when r belongs to that
/// run and the channel has a column, NaN otherwise.
float reference_at(const SampleRecord& r, const RunTarget* target, std::size_t channel);

}  // namespace shake::daemon
