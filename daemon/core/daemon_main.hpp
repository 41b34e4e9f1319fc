// shaketabled's life in the foreground: configuration, servo thread, socket, supervisor, and
// the orderly shutdown on SIGTERM/SIGINT (any run ramped down, valves to null, pressure off).
#pragma once

#include "daemon/options.hpp"

namespace shake::daemon {

/// Runs the daemon until SIGTERM/SIGINT; returns the process exit status.
int run_daemon(const Options& options);

}  // namespace shake::daemon
