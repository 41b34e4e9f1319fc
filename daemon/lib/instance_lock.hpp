// One daemon per socket. A second shaketabled started with the same --socket used to bind
// anew and, on exit, remove the socket of the first: a pressurised rig that nobody could stop
// or abort any more. The lock is an exclusive flock on a file beside the socket
// (`<socket>.lock`), taken before the daemon touches a board, held by the open file for the
// process's life (the kernel drops it when the process dies, however it dies) and never
// removed (removing a lock file lets two processes hold two different files).
#pragma once

#include <string>

namespace shake::daemon {

class InstanceLock {
 public:
  /// Takes the lock and writes this process's PID into the file. Throws std::runtime_error
  /// when another process holds it, naming that process's PID and the file, or when the file
  /// cannot be opened. Takes no lock for an empty path.
  explicit InstanceLock(const std::string& socket_path);
  ~InstanceLock();
  InstanceLock(const InstanceLock&) = delete;
  InstanceLock& operator=(const InstanceLock&) = delete;

  [[nodiscard]] const std::string& path() const { return path_; }
  /// The file that locks `socket_path`.
  static std::string lock_path(const std::string& socket_path);

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace shake::daemon
