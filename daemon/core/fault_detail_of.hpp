// A latched fault or a warning as the protocol types it (status, the fault and warning events).
#pragma once

#include "daemon/protocol/fault_detail.hpp"
#include "daemon/protocol/state_events.hpp"

namespace shake::config {
struct RigConfig;
}

namespace shake::daemon {

struct FaultRecord;

protocol::FaultDetail fault_detail_of(const FaultRecord& f, const config::RigConfig& rig);
/// The `fault` event: the actuator as its index (as it always was), its name beside it.
protocol::FaultEvent fault_event_of(const FaultRecord& f, const config::RigConfig& rig);

}  // namespace shake::daemon
