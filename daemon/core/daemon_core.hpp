// The daemon core: the operator commands of the protocol (daemon/protocol) on one RigSession.
//
// handle() runs on the socket thread and never waits on the servo, job or file thread: it
// parses the line into a typed request, checks who may send it and in which states
// (command_table.hpp), then either answers at once (status, set, stop, abort, ...) or hands
// the work to a worker (job thread: hydraulics, identify, play, iterate, campaign, reset; file
// thread: load-frf, load-reference, save-frf), whose typed result becomes the deferred reply.
// Stop and abort are counters the servo thread reads (never a wait), so that they work at
// every moment; a job's runs carry the ticket taken when it was accepted.
//
// The state is derived, not stored: Fault when the servo thread latched one; the job running
// says pressurising, depressurising, running or computing; Armed at high pressure with the
// servo holding; Idle otherwise. poll() (the supervisor, every few tens of milliseconds)
// publishes state changes and faults to subscribers.
//
// The handlers and what they hold live in DaemonCore::Impl (daemon_core_impl.hpp, for this
// folder's .cpp files only), so that the programs that make a core include this much.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/protocol/states.hpp"

namespace shake::daemon {

class RigSession;
class SocketServer;
class Telemetry;
struct PeerCredentials;
/// As daemon/lib/socket_server.hpp has it (a different one there does not compile).
using ConnectionId = std::uint64_t;

using protocol::DaemonState;

class DaemonCore {
 public:
  DaemonCore(RigSession& session, std::string data_dir);
  ~DaemonCore();
  DaemonCore(const DaemonCore&) = delete;
  DaemonCore& operator=(const DaemonCore&) = delete;

  void attach(SocketServer& server, Telemetry& telemetry);
  /// How the daemon last stopped (exit_marker.hpp), as `status` reports it.
  void set_previous_exit(std::string previous_exit);
  /// The socket server's handler (socket thread): one framed UTF-8 line. The reply line, or
  /// nothing when the reply comes later.
  std::optional<std::string> handle(ConnectionId conn, const PeerCredentials& peer,
                                    std::string_view line);
  void on_close(ConnectionId conn);

  [[nodiscard]] DaemonState state() const;
  /// Publishes state changes and newly latched faults (supervisor thread).
  void poll();
  /// SIGTERM: ramp any run down, let the jobs end, valves to null, pressure off.
  void shutdown();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shake::daemon
