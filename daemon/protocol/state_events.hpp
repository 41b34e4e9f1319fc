// The events of the rig's state, published by the supervisor's poll: a state change, a
// latched fault, a warning (an indicate-level crossing).
#pragma once

#include <optional>
#include <string>

#include "daemon/protocol/fault_detail.hpp"
#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

struct StateEvent {
  std::string state{};

  bool operator==(const StateEvent&) const = default;
  static constexpr const char* kEvent = "state";
  static constexpr const char* kTypeName = "StateEvent";
  static constexpr auto fields() {
    return std::tuple{field("state", &StateEvent::state, Presence::Required,
                            "the state it changed to (States, above)")};
  }
};

/// A latched fault: the facts of FaultDetail, and the actuator by its index as this event
/// always gave it (its name beside it).
struct FaultEvent : FaultFacts {
  int actuator = -1;
  std::optional<std::string> actuator_name{};

  bool operator==(const FaultEvent&) const = default;
  static constexpr const char* kEvent = "fault";
  static constexpr const char* kTypeName = "FaultEvent";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple_cat(FaultFacts::fields(),
                          std::tuple{field("actuator", &FaultEvent::actuator, Required,
                                           "the actuator's global index, -1 for none"),
                                     field("actuator_name", &FaultEvent::actuator_name, Nullable,
                                           "the actuator's name, for a fault of one actuator")});
  }
};

/// An indicate-level crossing: nothing was stopped.
struct WarningEvent : FaultDetail {
  bool operator==(const WarningEvent&) const = default;
  static constexpr const char* kEvent = "warning";
  static constexpr const char* kTypeName = "WarningEvent";
};

}  // namespace shake::protocol
