// A latched fault or a warning in words and as JSON, for the log, events and status (non-RT).
//
//   "sensor_implausible at T1_X1 (displacement, kinematic): 4.75 mm against 2 mm, abort;
//    valves null after 0 ms, at rest after 185 ms"
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "config/rig_config.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

/// One line naming what tripped, where, the value against the limit, the action and the
/// times to null and rest (those known so far).
std::string describe_fault(const FaultRecord& f, const config::RigConfig& rig);

/// {"fault", "action", "evidence", "sensor", "actuator", "candidates", "table", "dof", "value",
///  "limit", "tick", "time_s", "null_ms", "rest_ms", "escalated_by", "cause_present"}; absent
/// places are null.
nlohmann::json fault_json(const FaultRecord& f, const config::RigConfig& rig);

}  // namespace shake::daemon
