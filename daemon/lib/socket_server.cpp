#include "daemon/lib/socket_server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "daemon/protocol/replies.hpp"

namespace shake::daemon {
namespace {

std::runtime_error system_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

PeerCredentials credentials_of(int fd) {
  PeerCredentials p;
  ucred cred{};
  socklen_t len = sizeof cred;
  if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) {
    p.pid = cred.pid;
    p.uid = cred.uid;
    p.gid = cred.gid;
  }
  // The peer process's own supplementary groups (what its open() would be checked with).
  std::vector<gid_t> peer_groups(256);
  socklen_t glen = static_cast<socklen_t>(peer_groups.size() * sizeof(gid_t));
  if (getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, peer_groups.data(), &glen) == 0) {
    peer_groups.resize(glen / sizeof(gid_t));
    p.gids = peer_groups;
  }
  std::vector<char> buffer(16384);
  passwd pw{};
  passwd* found = nullptr;
  if (getpwuid_r(p.uid, &pw, buffer.data(), buffer.size(), &found) == 0 && found) {
    p.user = pw.pw_name;
    int count = 64;
    std::vector<gid_t> gids(static_cast<std::size_t>(count));
    if (getgrouplist(pw.pw_name, p.gid, gids.data(), &count) >= 0) {
      gids.resize(static_cast<std::size_t>(count));
    } else {
      gids = {p.gid};
    }
    for (gid_t g : gids) {
      group gr{};
      group* gfound = nullptr;
      std::vector<char> gbuf(16384);
      if (getgrgid_r(g, &gr, gbuf.data(), gbuf.size(), &gfound) == 0 && gfound) {
        p.groups.emplace_back(gr.gr_name);
      }
    }
  } else {
    p.user = std::to_string(p.uid);
  }
  return p;
}

}  // namespace

std::string PeerCredentials::describe() const {
  return "pid " + std::to_string(pid) + " uid " + std::to_string(uid) + " (" + user + ") gid " +
         std::to_string(gid);
}

SocketServer::SocketServer(std::string path, const std::string& group_name, Handler handler,
                           CloseHandler on_close)
    : path_(std::move(path)), handler_(std::move(handler)), on_close_(std::move(on_close)) {
  sockaddr_un addr{};
  if (path_.size() >= sizeof addr.sun_path) {
    throw std::runtime_error("socket path too long: " + path_);
  }
  if (pipe2(wake_pipe_, O_NONBLOCK | O_CLOEXEC) != 0) throw system_error("pipe2");
  listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw system_error("socket");
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
  // A socket file left by a crashed daemon is stale; anything else at the path is not ours.
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw std::runtime_error(path_ + " exists and is not a socket");
    unlink(path_.c_str());
  }
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    throw system_error("bind " + path_);
  }
  if (!group_name.empty()) {
    std::vector<char> buffer(16384);
    group gr{};
    group* found = nullptr;
    if (getgrnam_r(group_name.c_str(), &gr, buffer.data(), buffer.size(), &found) != 0 || !found) {
      throw std::runtime_error("daemon.socket_group: no group named '" + group_name + "'");
    }
    if (chown(path_.c_str(), static_cast<uid_t>(-1), gr.gr_gid) != 0) {
      throw system_error("chown " + path_);
    }
  }
  if (chmod(path_.c_str(), 0660) != 0) throw system_error("chmod " + path_);
  if (listen(listen_fd_, 16) != 0) throw system_error("listen " + path_);
}

SocketServer::~SocketServer() {
  for (auto& [id, c] : connections_) close(c->fd);
  if (listen_fd_ >= 0) {
    close(listen_fd_);
    unlink(path_.c_str());
  }
  for (int fd : wake_pipe_) {
    if (fd >= 0) close(fd);
  }
}

void SocketServer::wake() {
  const char byte = 1;
  [[maybe_unused]] const auto n = write(wake_pipe_[1], &byte, 1);
}

void SocketServer::stop() {
  stop_.store(true);
  wake();
}

bool SocketServer::send(ConnectionId id, std::string line) {
  {
    const std::lock_guard lock(mutex_);
    const auto it = connections_.find(id);
    if (it == connections_.end() || it->second->closing) return false;
    it->second->out += line;
  }
  wake();
  return true;
}

bool SocketServer::send_reply(ConnectionId id, std::string line) {
  {
    const std::lock_guard lock(mutex_);
    const auto it = connections_.find(id);
    if (it == connections_.end()) return false;
    it->second->pending_replies -= 1;
    if (it->second->closing) return false;
    it->second->out += line;
  }
  wake();
  return true;
}

void SocketServer::set_streaming(ConnectionId id, bool streaming) {
  {
    const std::lock_guard lock(mutex_);
    const auto it = connections_.find(id);
    if (it == connections_.end()) return;
    auto& n = it->second->streams;
    n = streaming ? n + 1 : std::max(0, n - 1);
  }
  wake();
}

void SocketServer::send_all(const std::vector<ConnectionId>& ids, const std::string& line) {
  {
    const std::lock_guard lock(mutex_);
    for (ConnectionId id : ids) {
      const auto it = connections_.find(id);
      if (it != connections_.end() && !it->second->closing) it->second->out += line;
    }
  }
  wake();
}

void SocketServer::accept_clients() {
  for (;;) {
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    c->peer = credentials_of(fd);
    const std::lock_guard lock(mutex_);
    connections_.emplace(next_id_++, std::move(c));
  }
}

void SocketServer::handle_line(ConnectionId id, Connection& c, const FramedLine& line) {
  using protocol::Error;
  using protocol::ErrorCode;
  std::optional<std::string> reply;
  if (line.oversized) {
    reply = protocol::reply_error(
        nullptr, Error{ErrorCode::LineTooLong, "request lines are limited to " +
                                                   std::to_string(kMaxLineBytes) + " bytes"});
  } else if (line.text.empty()) {
    return;  // blank lines are keep-alives
  } else if (!is_valid_utf8(line.text)) {
    reply = protocol::reply_error(nullptr,
                                  Error{ErrorCode::InvalidUtf8, "the line is not valid UTF-8"});
  } else {
    try {
      reply = handler_(id, c.peer, line.text);
    } catch (const std::exception& e) {
      reply = protocol::reply_error(nullptr, Error{ErrorCode::Internal, e.what()});
    }
  }
  const std::lock_guard lock(mutex_);
  if (reply) {
    c.out += *reply;
  } else {
    c.pending_replies += 1;
  }
}

void SocketServer::read_from(ConnectionId id, Connection& c) {
  char buffer[8192];
  for (;;) {
    const ssize_t n = read(c.fd, buffer, sizeof buffer);
    if (n > 0) {
      std::vector<FramedLine> lines;
      c.framer.feed(std::string_view(buffer, static_cast<std::size_t>(n)), lines);
      for (const auto& line : lines) handle_line(id, c, line);
      continue;
    }
    if (n == 0) {
      c.read_closed = true;  // half-close (e.g. socat at end of input): still owed replies
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      c.closing = true;
    }
    return;
  }
}

void SocketServer::flush(Connection& c) {
  const std::lock_guard lock(mutex_);
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    c.closing = true;
    return;
  }
}

void SocketServer::close_connection(ConnectionId id) {
  std::unique_ptr<Connection> c;
  {
    const std::lock_guard lock(mutex_);
    const auto it = connections_.find(id);
    if (it == connections_.end()) return;
    c = std::move(it->second);
    connections_.erase(it);
  }
  close(c->fd);
  if (on_close_) on_close_(id);
}

void SocketServer::run() {
  std::vector<pollfd> fds;
  std::vector<ConnectionId> ids;
  while (!stop_.load()) {
    fds.clear();
    ids.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({wake_pipe_[0], POLLIN, 0});
    {
      const std::lock_guard lock(mutex_);
      for (auto& [id, c] : connections_) {
        const short events =
            static_cast<short>((c->read_closed ? 0 : POLLIN) | (c->out.empty() ? 0 : POLLOUT));
        fds.push_back({c->fd, events, 0});
        ids.push_back(id);
      }
    }
    if (poll(fds.data(), fds.size(), 1000) < 0 && errno != EINTR) return;
    if (fds[1].revents & POLLIN) {
      char drain[256];
      while (read(wake_pipe_[0], drain, sizeof drain) > 0) {
      }
    }
    if (fds[0].revents & POLLIN) accept_clients();
    std::vector<ConnectionId> closed;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      Connection* c = nullptr;
      {
        const std::lock_guard lock(mutex_);
        const auto it = connections_.find(ids[i]);
        if (it != connections_.end()) c = it->second.get();
      }
      if (c == nullptr) continue;
      const short re = fds[i + 2].revents;
      if (re & POLLIN) read_from(ids[i], *c);
      if (re & (POLLHUP | POLLERR)) c->closing = true;
      flush(*c);
      bool done = c->closing;
      if (c->read_closed) {
        const std::lock_guard lock(mutex_);
        done = done || (c->out.empty() && c->pending_replies <= 0 && c->streams == 0);
      }
      if (done) closed.push_back(ids[i]);
    }
    // Output queued by other threads for connections without POLLOUT yet.
    {
      std::vector<Connection*> pending;
      {
        const std::lock_guard lock(mutex_);
        for (auto& [id, c] : connections_) {
          if (!c->out.empty()) pending.push_back(c.get());
        }
      }
      for (Connection* c : pending) flush(*c);
    }
    for (ConnectionId id : closed) close_connection(id);
  }
}

}  // namespace shake::daemon
