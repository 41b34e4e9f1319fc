// `shakectl [--socket PATH] [--json] COMMAND ...`: the daemon's commands over its socket.
// Human-readable output by default, the raw reply line with --json; a progress bar on stderr
// while a run plays, only when stderr is a terminal. Exit: 0 ok, 1 the daemon refused,
// 2 usage, 3 cannot connect.
#pragma once

#include <string>
#include <vector>

namespace shake::daemon::shakectl {

struct GlobalOptions {
  std::string socket;
  bool json = false;
};

/// True when `name` is a socket command.
bool is_socket_command(const std::string& name);
/// Runs args[0] (a socket command) with its arguments; returns the exit status.
int run_socket_command(const GlobalOptions& options, const std::vector<std::string>& args);
/// The socket commands and their arguments, for `shakectl --help`.
const char* socket_usage();

}  // namespace shake::daemon::shakectl
