// `shakectl [--socket PATH] [--json] COMMAND ...`: the daemon's commands over its socket.
// Human-readable output by default, the raw reply line with --json; a progress bar on stderr
// while a run plays, only when stderr is a terminal. Ctrl-C while a command that moves the
// table waits sends `stop`, a second one `abort` (--detach: leaves the run going instead).
// Exit: 0 ok, 1 the daemon refused, 2 usage, 3 cannot connect, 130 detached by Ctrl-C.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace shake::daemon::shakectl {

struct GlobalOptions {
  std::string socket;
  bool json = false;
  /// Ctrl-C leaves the run going and shakectl detaches (the default: stop, then abort).
  bool detach = false;
};

/// Sends `request` (a request line of the protocol, without id) and shows the reply, the
/// events or the stream; returns the exit status.
int run_socket_command(const GlobalOptions& options, nlohmann::json request);

}  // namespace shake::daemon::shakectl
