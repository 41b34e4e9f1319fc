// The servo loop's timing and the backend's cost as `status` gives them (microseconds).
#pragma once

#include "daemon/protocol/status_reply.hpp"

namespace shake::hal {
struct IoStats;
}
namespace shake::daemon::rt {
struct LatencySnapshot;
}

namespace shake::daemon {

/// `deadline_fault`: the `deadline` fault is latched.
protocol::LoopStatus loop_status_of(const rt::LatencySnapshot& latency, bool deadline_fault,
                                    const hal::IoStats& io);

}  // namespace shake::daemon
