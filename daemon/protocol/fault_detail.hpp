// A latched fault or a warning, as `status` (fault_detail, last_warning) and the `warning`
// event give it: what tripped, where, the value against the limit, when, and how the rig came
// to rest. The `fault` event carries the same facts with the actuator's index
// (state_events.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

/// What every report of a trip says, whatever it calls the actuator.
struct FaultFacts {
  std::string fault{};
  std::string action{};
  std::string evidence{};
  std::optional<std::string> sensor{};
  std::vector<std::string> candidates{};
  std::optional<std::string> table{};
  std::optional<std::string> dof{};
  double value = 0;
  double limit = 0;
  std::uint64_t tick = 0;
  double time_s = 0;
  std::optional<double> null_ms{};
  std::optional<double> rest_ms{};
  std::optional<std::string> escalated_by{};
  bool cause_present = false;

  bool operator==(const FaultFacts&) const = default;
  static constexpr const char* kTypeName = "FaultFacts";
  static constexpr auto fields() {
    using enum Presence;
    using F = FaultFacts;
    return std::tuple{
        field("fault", &F::fault, Required, "the fault's code, e.g. `stroke_limit`"),
        field("action", &F::action, Required,
              "what the trip did: indicate, stop, abort or hydraulics_off"),
        field("evidence", &F::evidence, Required,
              "how it was found: none (a plain limit), range, parity, kinematic, flow, response, "
              "frozen"),
        field("sensor", &F::sensor, Nullable,
              "displacement, pressure or acceleration, for a sensor fault"),
        field("candidates", &F::candidates, Required,
              "actuators that explain it equally well (the named one among them)"),
        field("table", &F::table, Nullable, "the table, for a fault of a table's motion"),
        field("dof", &F::dof, Nullable, "x, y, z, roll, pitch or yaw, for a fault of one DOF"),
        field("value", &F::value, Required, "what was measured (SI; g for accelerations)"),
        field("limit", &F::limit, Required, "the threshold it crossed"),
        field("tick", &F::tick, Required, "the servo tick it latched in"),
        field("time_s", &F::time_s, Required, "the rig time of that tick"),
        field("null_ms", &F::null_ms, Nullable, "ms from the trip until every valve was null"),
        field("rest_ms", &F::rest_ms, Nullable, "ms from the trip until the table was at rest"),
        field("escalated_by", &F::escalated_by, Nullable,
              "a later trip with a stronger action (the first cause is kept)"),
        field("cause_present", &F::cause_present, Required,
              "what tripped still fails now (`reset` is refused while it does)")};
  }
};

/// status's fault_detail and last_warning, and the `warning` event.
struct FaultDetail : FaultFacts {
  std::optional<std::string> actuator{};

  bool operator==(const FaultDetail&) const = default;
  static constexpr const char* kTypeName = "FaultDetail";
  static constexpr auto fields() {
    return std::tuple_cat(FaultFacts::fields(),
                          std::tuple{field("actuator", &FaultDetail::actuator, Presence::Nullable,
                                           "the actuator's name, for a fault of one actuator")});
  }
};

}  // namespace shake::protocol
