// Every event a connection may get: on a subscribed one the state, fault, warning, job and
// iteration events; on a monitoring one the stream's lines.
#pragma once

#include <tuple>

#include "daemon/protocol/job_events.hpp"
#include "daemon/protocol/monitor_events.hpp"
#include "daemon/protocol/state_events.hpp"

namespace shake::protocol {

using EventTypes = std::tuple<StateEvent, FaultEvent, WarningEvent, ProgressEvent, RunEvent,
                              IterationEvent, JobEvent, SampleEvent, GapEvent, MonitorEndEvent>;

}  // namespace shake::protocol
