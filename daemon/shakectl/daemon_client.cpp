#include "daemon/shakectl/daemon_client.hpp"

#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace shake::daemon::shakectl {

DaemonClient::~DaemonClient() {
  if (fd_ >= 0) close(fd_);
}

namespace {

/// The daemon runs, but this user may not use its socket: say who may.
std::string permission_advice(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return " (this user may not reach the socket's folder)";
  const group* g = getgrgid(st.st_gid);
  const std::string name = g != nullptr ? g->gr_name : std::to_string(st.st_gid);
  if ((st.st_mode & S_IRWXG) == 0) {
    return ": the socket is its owner's only (the rig file names no daemon.socket_group); run "
           "shakectl as the user who started shaketabled";
  }
  return ": this user must be in the socket's group '" + name +
         "' (daemon.socket_group): sudo usermod -aG " + name + " $USER, then log in again";
}

}  // namespace

std::optional<std::string> DaemonClient::connect(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path) return "socket path too long: " + path;
  fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return std::string("socket: ") + std::strerror(errno);
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    const std::string why = std::strerror(err);
    close(fd_);
    fd_ = -1;
    if (err == EACCES) return "cannot connect to " + path + ": " + why + permission_advice(path);
    return "cannot connect to " + path + ": " + why + " (is shaketabled running? --socket PATH)";
  }
  return std::nullopt;
}

bool DaemonClient::send_line(const std::string& line) {
  const std::string bytes = line + "\n";
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::optional<std::string> DaemonClient::read_line() {
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    char chunk[8192];
    const ssize_t n = read(fd_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return std::nullopt;
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

bool DaemonClient::wait_for_line_or(int other_fd) {
  if (buffer_.find('\n') != std::string::npos) return true;
  for (;;) {
    pollfd fds[2] = {{fd_, POLLIN, 0}, {other_fd, POLLIN, 0}};
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;  // the interrupt's byte is in other_fd: poll again
      return true;                   // let read_line() report the failure
    }
    if ((fds[1].revents & POLLIN) != 0) return false;
    if (fds[0].revents != 0) return true;
  }
}

}  // namespace shake::daemon::shakectl
