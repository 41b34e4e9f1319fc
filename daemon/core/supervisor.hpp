// The supervisor thread: waits on a signalfd for SIGTERM/SIGINT (blocked in every thread, so
// no work happens in a handler), publishes state changes every 50 ms, and pings the systemd
// watchdog only while the servo loop makes progress.
//
// Watchdog: WATCHDOG=1 is sent at half the unit's WatchdogSec when the RT thread's tick
// counter advanced within daemon.watchdog_progress_s (watchdog_gate.hpp says when exactly).
#pragma once

#include <cstdint>

#include "daemon/core/watchdog_gate.hpp"

namespace shake::daemon {

class DaemonCore;
class RigSession;

/// Blocks SIGTERM and SIGINT in the calling thread (call before any thread starts, so that
/// every thread inherits the mask) and returns a signalfd for them; throws on failure.
int block_termination_signals();

class Supervisor {
 public:
  Supervisor(int signal_fd, RigSession& session, DaemonCore& core);
  /// Runs until SIGTERM/SIGINT; returns the signal's number.
  int run();

 private:
  int signal_fd_;
  RigSession& session_;
  DaemonCore& core_;
  std::uint64_t watchdog_usec_ = 0;
  WatchdogGate gate_;
};

}  // namespace shake::daemon
