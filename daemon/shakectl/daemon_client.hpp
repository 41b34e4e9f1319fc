// shakectl's side of the operator socket: one connection, JSON lines each way.
#pragma once

#include <optional>
#include <string>

namespace shake::daemon::shakectl {

inline constexpr int kExitNoDaemon = 3;  ///< cannot connect to the daemon's socket
/// The systemd unit's socket (RuntimeDirectory=shaketabled).
inline constexpr const char* kDefaultSocket = "/run/shaketabled/shaketabled.sock";

class DaemonClient {
 public:
  DaemonClient() = default;
  ~DaemonClient();
  DaemonClient(const DaemonClient&) = delete;
  DaemonClient& operator=(const DaemonClient&) = delete;

  /// Connects; on failure returns the reason.
  std::optional<std::string> connect(const std::string& path);
  bool send_line(const std::string& line);
  /// The next line, or nothing when the daemon closed the connection.
  std::optional<std::string> read_line();
  /// Waits until read_line() has something (a line buffered or bytes to read: true) or
  /// `other_fd` is readable (false).
  bool wait_for_line_or(int other_fd);

 private:
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace shake::daemon::shakectl
