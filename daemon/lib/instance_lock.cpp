#include "daemon/lib/instance_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

#include "daemon/rt/errno_text.hpp"

namespace shake::daemon {
namespace {

/// The PID the holder wrote, as text ("unknown" when it has not written it yet).
std::string holder_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  std::string pid(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown" : pid;
}

}  // namespace

std::string InstanceLock::lock_path(const std::string& socket_path) {
  return socket_path + ".lock";
}

InstanceLock::InstanceLock(const std::string& socket_path) {
  if (socket_path.empty()) return;
  path_ = lock_path(socket_path);
  // O_NOFOLLOW: a symlink planted at the lock's path is not followed into another file.
  fd_ = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) {
    throw std::runtime_error("cannot open the instance lock " + path_ + ": " +
                             rt::errno_text(errno));
  }
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string pid = err == EWOULDBLOCK ? holder_pid(fd_) : "";
    close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw std::runtime_error("another shaketabled (pid " + pid + ") serves " + socket_path +
                               " (it holds " + path_ +
                               "): stop it first; this one leaves the socket and the boards alone");
    }
    throw std::runtime_error("cannot lock " + path_ + ": " + rt::errno_text(err));
  }
  const std::string pid = std::to_string(getpid()) + "\n";
  if (ftruncate(fd_, 0) != 0 ||
      pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    close(fd_);
    fd_ = -1;
    throw std::runtime_error("cannot write the PID into " + path_ + ": " + rt::errno_text(err));
  }
}

InstanceLock::~InstanceLock() {
  if (fd_ >= 0) close(fd_);  // releases the lock; the file stays (see the header)
}

}  // namespace shake::daemon
