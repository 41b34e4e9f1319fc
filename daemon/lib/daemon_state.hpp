// The daemon's operating states and which operator commands each one allows.
//
//   Idle       hydraulics off or pressurising; valves at null
//   Armed      high pressure, servo holding position; ready for a job
//   Running    a drive is playing (identification, learning, control or a plain play)
//   Computing  the learning thread works between runs; the table holds position
//   Fault      latched with its reason until `reset`; valves at null, pressure off
//
// Transitions happen in the daemon core; this file only says what an operator may ask for in
// each state, so that a refusal names the state and what would be needed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shake::daemon {

enum class DaemonState : std::uint8_t { Idle, Armed, Running, Computing, Fault };

const char* state_name(DaemonState s);

/// Why `command` is refused in `state`, or nothing when it is allowed.
std::optional<std::string> refusal(DaemonState state, std::string_view command);

}  // namespace shake::daemon
