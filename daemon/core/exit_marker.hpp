// Why the daemon last stopped, kept in its data folder (`previous-exit`), so that a restart
// (systemd's Restart=, a crash, a watchdog kill) says so in its log and in `status` instead of
// starting as if nothing had happened. The daemon writes `running` once its servo thread runs
// and `clean` after an orderly shutdown; a process that dies leaves `running`, which the
// unit's ExecStopPost (`shaketabled --record-exit`) turns into what systemd saw
// ($SERVICE_RESULT, $EXIT_CODE, $EXIT_STATUS: systemd.exec(5)). Without that hook a death
// reads `unknown`. Whatever the previous exit, a start is with hydraulics off and the servo
// off: pressure needs an operator's `hydraulics on`.
#pragma once

#include <string>

namespace shake::daemon {

inline constexpr const char* kExitMarkerFile = "previous-exit";

/// `clean`, `signal NAME`, `watchdog`, `crash` or `unknown` (no marker, or one left at
/// `running`: the process died and nothing recorded how).
std::string read_previous_exit(const std::string& data_dir);
/// Atomically (a temporary file renamed over the marker); false if it could not be written.
bool write_exit_marker(const std::string& data_dir, const std::string& what);

/// What systemd's ExecStopPost environment says of the exit, for a marker left at `running`:
/// `watchdog`, `crash` (a core dump or a failing exit status), `signal NAME`, or empty when it
/// says nothing more (an orderly exit wrote `clean` itself). Null arguments are unset variables.
std::string exit_from_systemd(const char* service_result, const char* exit_code,
                              const char* exit_status);

/// `shaketabled --record-exit`: updates a marker left at `running` from the environment;
/// returns what the marker says afterwards.
std::string record_exit(const std::string& data_dir);

}  // namespace shake::daemon
