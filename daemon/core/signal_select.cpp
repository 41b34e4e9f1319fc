#include "daemon/core/signal_select.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

namespace shake::daemon {
namespace {

char* write_float(float v, char* first) {
  constexpr std::string_view kNull = "null";  // JSON has no NaN or infinity
  if (!std::isfinite(v)) return std::copy(kNull.begin(), kNull.end(), first);
  return std::to_chars(first, first + SignalRef::kMaxJsonChars, v).ptr;
}

/// Pressures go out in MPa, the unit of `status` and of docs/protocol.md (the record holds Pa).
float mpa(float pa) {
  return static_cast<float>(static_cast<double>(pa) / 1e6);
}

}  // namespace

double SignalRef::value(const SampleRecord& r, const RunTarget* target) const {
  switch (kind) {
    case Kind::Displacement:
      return r.displacement_m[index];
    case Kind::Pressure:
      return static_cast<double>(r.pressure_pa[index]) / 1e6;
    case Kind::Acceleration:
      return r.acceleration_g[index];
    case Kind::Valve:
      return r.valve[index];
    case Kind::Drive:
      return r.drive_m[index];
    case Kind::Feedback:
      return r.feedback_m[index];
    case Kind::Response:
      return r.response_g[index];
    case Kind::Error:
      return static_cast<double>(r.drive_m[index]) - static_cast<double>(r.feedback_m[index]);
    case Kind::Reference:
      return reference_at(r, target, index);
    case Kind::Supply:
      return static_cast<double>(r.supply_pressure_pa) / 1e6;
    case Kind::ServoMode:
      return r.servo_mode;
    case Kind::RunIndex:
      return static_cast<double>(r.run_index);
  }
  return 0.0;
}

char* SignalRef::write_json(const SampleRecord& r, const RunTarget* target, char* first) const {
  char* const last = first + kMaxJsonChars;
  switch (kind) {
    case Kind::Displacement:
      return write_float(r.displacement_m[index], first);
    case Kind::Pressure:
      return write_float(mpa(r.pressure_pa[index]), first);
    case Kind::Acceleration:
      return write_float(r.acceleration_g[index], first);
    case Kind::Valve:
      return write_float(r.valve[index], first);
    case Kind::Drive:
      return write_float(r.drive_m[index], first);
    case Kind::Feedback:
      return write_float(r.feedback_m[index], first);
    case Kind::Response:
      return write_float(r.response_g[index], first);
    case Kind::Error:  // exact in double, then kept at the precision of what was recorded
      return write_float(static_cast<float>(value(r)), first);
    case Kind::Reference:  // null outside a control run
      return write_float(reference_at(r, target, index), first);
    case Kind::Supply:
      return write_float(mpa(r.supply_pressure_pa), first);
    case Kind::ServoMode:
      return std::to_chars(first, last, r.servo_mode).ptr;
    case Kind::RunIndex:
      return std::to_chars(first, last, r.run_index).ptr;
  }
  return write_float(0.0F, first);
}

SignalLookup find_signal(const config::RigConfig& rig, const std::string& name) {
  using K = SignalRef::Kind;
  if (name == "supply_pressure") return {SignalRef{K::Supply, 0}, ""};
  if (name == "servo_mode") return {SignalRef{K::ServoMode, 0}, ""};
  if (name == "run_index") return {SignalRef{K::RunIndex, 0}, ""};
  const auto dot = name.rfind('.');
  const std::string owner = name.substr(0, dot);
  const std::string what = dot == std::string::npos ? "" : name.substr(dot + 1);
  const int actuator = rig.actuator_index(owner);
  if (dot != std::string::npos && actuator >= 0) {
    const auto i = static_cast<std::size_t>(actuator);
    if (what == "displacement") return {SignalRef{K::Displacement, i}, ""};
    if (what == "pressure") return {SignalRef{K::Pressure, i}, ""};
    if (what == "acceleration") return {SignalRef{K::Acceleration, i}, ""};
    if (what == "valve") return {SignalRef{K::Valve, i}, ""};
    return {std::nullopt, "signal '" + name +
                              "': an actuator has .displacement, .pressure, .acceleration, .valve"};
  }
  for (std::size_t c = 0; c < rig.channels.size(); ++c) {
    if (dot == std::string::npos || rig.channels[c].name != owner) continue;
    if (what == "drive") return {SignalRef{K::Drive, c}, ""};
    if (what == "feedback") return {SignalRef{K::Feedback, c}, ""};
    if (what == "response") return {SignalRef{K::Response, c}, ""};
    if (what == "error") return {SignalRef{K::Error, c}, ""};
    if (what == "reference") return {SignalRef{K::Reference, c}, ""};
    return {std::nullopt, "signal '" + name +
                              "': a channel has .drive, .feedback, .response, .error, .reference"};
  }
  return {std::nullopt, "unknown signal '" + name +
                            "': <actuator>.displacement|pressure|acceleration|valve, "
                            "<channel>.drive|feedback|response|error|reference, supply_pressure, "
                            "servo_mode, run_index"};
}

float reference_at(const SampleRecord& r, const RunTarget* target, std::size_t channel) {
  const auto c = static_cast<Eigen::Index>(channel);
  const bool has = target != nullptr && r.run_id == target->run_id && r.run_index >= 0 &&
                   r.run_index < target->g.rows() && c < target->g.cols();
  return has ? target->g(static_cast<Eigen::Index>(r.run_index), c)
             : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace shake::daemon
