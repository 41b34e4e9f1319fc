#include "daemon/lib/socket_server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <linux/sockios.h>
#include <poll.h>
#include <pwd.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "daemon/lib/admission.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/protocol/utf8.hpp"
#include "daemon/rt/errno_text.hpp"

namespace shake::daemon {
namespace {

std::runtime_error system_error(const std::string& what) {
  return std::runtime_error(what + ": " + rt::errno_text(errno));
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

/// True when a connect to `addr` is accepted: a live server, not a crashed daemon's file.
bool someone_listens(const sockaddr_un& addr) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return false;
  // EAGAIN: its backlog is full, so it listens too. ECONNREFUSED: nobody does.
  const bool listens =
      connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0 || errno == EAGAIN;
  close(fd);
  return listens;
}

}  // namespace

std::string PeerCredentials::describe() const {
  return "pid " + std::to_string(pid) + " uid " + std::to_string(uid) + " (" + user + ") gid " +
         std::to_string(gid);
}

SocketServer::SocketServer(std::string path, const std::string& group_name, Handler handler,
                           CloseHandler on_close, SocketLimits limits)
    : path_(std::move(path)),
      handler_(std::move(handler)),
      on_close_(std::move(on_close)),
      limits_(limits) {
  sockaddr_un addr{};
  if (path_.size() >= sizeof addr.sun_path) {
    throw std::runtime_error("socket path too long: " + path_);
  }
  if (pipe2(wake_pipe_, O_NONBLOCK | O_CLOEXEC) != 0) throw system_error("pipe2");
  listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw system_error("socket");
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
  // A socket file left by a crashed daemon is stale; one that accepts a connection is another
  // daemon's (removing it would leave that daemon unreachable); anything else is not ours.
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw std::runtime_error(path_ + " exists and is not a socket");
    if (someone_listens(addr)) {
      throw std::runtime_error("another process listens on " + path_ + ": not replacing it");
    }
    unlink(path_.c_str());
  }
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    throw system_error("bind " + path_);
  }
  if (lstat(path_.c_str(), &st) == 0) {
    socket_dev_ = st.st_dev;
    socket_ino_ = st.st_ino;
  }
  try {
    restrict_and_listen(group_name);
  } catch (...) {
    // The destructor does not run for a constructor that throws: a refused start leaves no
    // socket file behind.
    close(listen_fd_);
    unlink_own_socket();
    for (int fd : wake_pipe_) close(fd);
    throw;
  }
}

void SocketServer::unlink_own_socket() const {
  // Only the file this server bound: one put there since (by hand, or by a daemon started
  // while this one's lock was not in force) is left alone.
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0 && S_ISSOCK(st.st_mode) && st.st_dev == socket_dev_ &&
      st.st_ino == socket_ino_) {
    unlink(path_.c_str());
  }
}

void SocketServer::restrict_and_listen(const std::string& group_name) {
  // With a group: owner and group (0660). Without: the owner only (0600), so that a
  // simulated rig started by a user needs no group of its own.
  mode_t mode = 0600;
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
    mode = 0660;
  }
  if (chmod(path_.c_str(), mode) != 0) throw system_error("chmod " + path_);
  if (listen(listen_fd_, 16) != 0) throw system_error("listen " + path_);
}

SocketServer::~SocketServer() {
  for (auto& [id, c] : connections_) close(c->fd);
  if (listen_fd_ >= 0) {
    close(listen_fd_);
    unlink_own_socket();
  }
  for (int fd : wake_pipe_) {
    if (fd >= 0) close(fd);
  }
}

void SocketServer::wake() {
  if (wake_pending_.exchange(true)) return;  // the poll thread has not woken for the last one
  const char byte = 1;
  [[maybe_unused]] const auto n = write(wake_pipe_[1], &byte, 1);
}

void SocketServer::stop() {
  stop_.store(true);
  wake();
}

bool SocketServer::queue_locked(Connection& c, std::string_view bytes, Clock::time_point now) {
  if (!c.closing.empty()) return false;
  if (c.out.size() + bytes.size() > limits_.max_queued) {
    // Never drop a reply or an event silently: a client that cannot take them is let go.
    c.closing = "left " + std::to_string(c.out.size() / 1024) + " KiB unread (limit " +
                std::to_string(limits_.max_queued / 1024) + " KiB)";
    c.out.clear();
    return false;
  }
  if (c.out.empty()) c.waiting_since = now;
  c.out.append(bytes);
  return true;
}

bool SocketServer::send(ConnectionId id, std::string_view lines) {
  bool queued = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = connections_.find(id);
    if (it == connections_.end()) return false;
    queued = queue_locked(*it->second, lines, Clock::now());
  }
  wake();
  return queued;
}

bool SocketServer::send_reply(ConnectionId id, std::string_view line) {
  bool queued = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = connections_.find(id);
    if (it == connections_.end()) return false;
    it->second->pending_replies -= 1;
    queued = queue_locked(*it->second, line, Clock::now());
  }
  wake();
  return queued;
}

std::size_t SocketServer::stream_room(ConnectionId id) {
  const std::lock_guard lock(mutex_);
  const auto it = connections_.find(id);
  if (it == connections_.end() || !it->second->closing.empty()) return 0;
  const std::size_t queued = it->second->out.size();
  return queued < limits_.stream_budget ? limits_.stream_budget - queued : 0;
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

void SocketServer::send_all(const std::vector<ConnectionId>& ids, std::string_view line) {
  {
    const std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    for (ConnectionId id : ids) {
      const auto it = connections_.find(id);
      if (it != connections_.end()) queue_locked(*it->second, line, now);
    }
  }
  wake();
}

void SocketServer::accept_clients() {
  const AdmissionLimits admission{limits_.max_connections, limits_.max_per_user};
  // A bounded number per round, so that a storm of connections cannot hold the loop.
  for (int i = 0; i < 16; ++i) {
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    c->peer = credentials_of(fd);
    const auto now = Clock::now();
    c->opened = now;
    c->last_request = now;
    const std::lock_guard lock(mutex_);
    const auto held = [this] {
      std::map<uid_t, std::size_t> open;
      for (const auto& [id, other] : connections_) {
        if (other->displaced.empty() && other->closing.empty()) ++open[other->peer.uid];
      }
      return open;
    };
    Admission a = admit(held(), c->peer.uid, admission);
    // Before refusing or displacing anyone: clients that already hung up (a shakectl that got
    // its reply) are not holding anything, though this round has not closed them yet.
    if (a.kind != Admission::Kind::Admit && mark_hung_up_locked() > 0) {
      a = admit(held(), c->peer.uid, admission);
    }
    if (a.kind == Admission::Kind::Refuse) {
      const std::string refusal = protocol::reply_error(
          nullptr, protocol::Error{protocol::ErrorCode::TooManyConnections, a.reason});
      [[maybe_unused]] const auto n = ::send(fd, refusal.data(), refusal.size(), MSG_NOSIGNAL);
      spdlog::warn("connection refused ({}): {}", c->peer.describe(), a.reason);
      close(fd);
      continue;
    }
    if (a.kind == Admission::Kind::EvictThenAdmit) displace_one_of(a.evict_from, now);
    connections_.emplace(next_id_++, std::move(c));
  }
}

std::size_t SocketServer::mark_hung_up_locked() {
  std::vector<pollfd> fds;
  std::vector<Connection*> conns;
  for (auto& [id, c] : connections_) {
    if (!c->closing.empty()) continue;
    fds.push_back({c->fd, POLLRDHUP, 0});
    conns.push_back(c.get());
  }
  if (fds.empty() || poll(fds.data(), fds.size(), 0) <= 0) return 0;
  std::size_t marked = 0;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    // Hung up entirely, or shut its sending side with no request unread and nothing owed to it
    // (a half-closed client that still awaits a reply, socat's, stays).
    int unread = 0;
    const bool half_closed_done = (fds[i].revents & POLLRDHUP) != 0 &&
                                  ioctl(fds[i].fd, FIONREAD, &unread) == 0 && unread == 0 &&
                                  conns[i]->pending_replies <= 0 && conns[i]->streams == 0;
    if ((fds[i].revents & (POLLHUP | POLLERR)) != 0 || half_closed_done) {
      conns[i]->closing = "the client is gone";
      ++marked;
    }
  }
  return marked;
}

void SocketServer::displace_one_of(uid_t uid, Clock::time_point now) {
  Connection* victim = nullptr;
  const auto busy = [](const Connection& c) { return c.streams > 0 || c.pending_replies > 0; };
  for (auto& [id, c] : connections_) {
    if (c->peer.uid != uid || !c->displaced.empty() || !c->closing.empty()) continue;
    if (victim == nullptr || busy(*victim) > busy(*c) ||
        (busy(*victim) == busy(*c) && c->last_request < victim->last_request)) {
      victim = c.get();
    }
  }
  if (victim == nullptr) return;
  victim->displaced = "displaced: the daemon's " + std::to_string(limits_.max_connections) +
                      " connections were taken and this user held the most";
  const std::string line = protocol::reply_error(
      nullptr, protocol::Error{protocol::ErrorCode::TooManyConnections,
                               "closed to let another user in: the daemon serves at most " +
                                   std::to_string(limits_.max_connections) +
                                   " connections at once and this user held the most"});
  queue_locked(*victim, line, now);
}

void SocketServer::handle_line(ConnectionId id, Connection& c, const FramedLine& line) {
  using protocol::Error;
  using protocol::ErrorCode;
  std::optional<std::string> reply;
  if (line.oversized) {
    reply = protocol::reply_error(
        nullptr, Error{ErrorCode::LineTooLong,
                       "request lines are limited to " + std::to_string(kMaxLineBytes) + " bytes"});
  } else if (line.text.empty()) {
    return;  // blank lines are keep-alives (they do not count as a request)
  } else if (!protocol::is_valid_utf8(line.text)) {
    reply = protocol::reply_error(nullptr,
                                  Error{ErrorCode::InvalidUtf8, "the line is not valid UTF-8"});
  } else {
    c.sent_request = true;
    c.last_request = Clock::now();
    try {
      reply = handler_(id, c.peer, line.text);
    } catch (const std::exception& e) {
      reply = protocol::reply_error(nullptr, Error{ErrorCode::Internal, e.what()});
    }
  }
  const std::lock_guard lock(mutex_);
  if (reply) {
    queue_locked(c, *reply, Clock::now());
  } else {
    c.pending_replies += 1;
  }
}

void SocketServer::read_from(ConnectionId id, Connection& c) {
  // One bounded read per round: a client that floods requests cannot hold the loop, and the
  // replies of one read stay well inside the queue's limit (see read_pause).
  char buffer[8192];
  const std::size_t want = std::min(sizeof buffer, limits_.read_chunk);
  const ssize_t n = read(c.fd, buffer, want);
  if (n > 0) {
    std::vector<FramedLine> lines;
    c.framer.feed(std::string_view(buffer, static_cast<std::size_t>(n)), lines);
    for (const auto& line : lines) handle_line(id, c, line);
    return;
  }
  if (n == 0) {
    c.read_closed = true;  // half-close (e.g. socat at end of input): still owed replies
    std::vector<FramedLine> last;
    c.framer.finish(last);  // a last request without its newline is answered too
    for (const auto& line : last) handle_line(id, c, line);
  } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
    const std::lock_guard lock(mutex_);
    if (c.closing.empty()) c.closing = "read failed: " + rt::errno_text(errno);
  }
}

namespace {

/// Bytes the kernel holds that the peer has not read yet, or 0 if it cannot tell.
int kernel_unread(int fd) {
  int queued = 0;
  return ioctl(fd, SIOCOUTQ, &queued) == 0 ? queued : 0;
}

}  // namespace

void SocketServer::note_client_progress(Connection& c, Clock::time_point now) {
  const int unread = kernel_unread(c.fd);
  if (unread < c.kernel_unread) c.waiting_since = now;  // the client read some
  c.kernel_unread = unread;
}

void SocketServer::flush(Connection& c, Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (!c.out.empty()) note_client_progress(c, now);
  bool sent = false;
  // One chunk (16 KiB) a call: the kernel frees a message once the client read all of it,
  // so this is also how finely note_client_progress sees a slow reader's progress.
  constexpr std::size_t kPieces = 1;
  iovec pieces[kPieces];
  while (!c.out.empty() && !c.blocked) {
    msghdr msg{};
    msg.msg_iov = pieces;
    msg.msg_iovlen = c.out.front(pieces, kPieces);
    const ssize_t n = ::sendmsg(c.fd, &msg, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      // Not progress by itself: a kernel with room left takes bytes a stalled client never
      // reads (seen: small lines taken for 20 s after the client stopped).
      c.out.consume(static_cast<std::size_t>(n));
      sent = true;
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      c.blocked = true;  // until POLLOUT
      break;
    }
    if (n < 0 && errno == EINTR) continue;
    if (c.closing.empty()) c.closing = "the client is gone";
    c.out.clear();
    return;
  }
  if (sent) c.kernel_unread = kernel_unread(c.fd);
}

bool SocketServer::finished(Connection& c, Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (!c.closing.empty()) return true;
  if (!c.displaced.empty() && c.out.empty()) {
    c.closing = c.displaced;
    return true;
  }
  if (!c.sent_request && now - c.opened > limits_.first_line_timeout) {
    char why[64];
    std::snprintf(why, sizeof why, "sent no request for %g s",
                  static_cast<double>(limits_.first_line_timeout.count()) / 1e3);
    c.closing = why;
    return true;
  }
  if (!c.out.empty() && now - c.waiting_since > limits_.stall_timeout) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now - c.waiting_since);
    c.closing = "took nothing for " + std::to_string(static_cast<double>(ms.count()) / 1e3) +
                " s with " + std::to_string(c.out.size() / 1024) + " KiB waiting";
    return true;
  }
  return c.read_closed && c.out.empty() && c.pending_replies <= 0 && c.streams == 0;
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
  // A client that went away is ordinary; one the daemon let go is worth a line in the log.
  if (!c->closing.empty() && c->closing != "the client is gone") {
    spdlog::warn("connection {} ({}): {}: closed", id, c->peer.describe(), c->closing);
  }
  close(c->fd);
  if (on_close_) on_close_(id);
}

void SocketServer::run() {
  std::vector<pollfd> fds;
  std::vector<ConnectionId> ids;
  std::vector<ConnectionId> done;
  std::optional<Clock::time_point> drain_until;
  for (;;) {
    const auto round = Clock::now();
    if (stop_.load() && !drain_until) drain_until = round + limits_.drain_timeout;
    const bool draining = drain_until.has_value();
    fds.clear();
    ids.clear();
    fds.push_back({draining ? -1 : listen_fd_, POLLIN, 0});  // poll ignores a negative fd
    fds.push_back({wake_pipe_[0], POLLIN, 0});
    bool output_waiting = false;
    {
      const std::lock_guard lock(mutex_);
      for (auto& [id, c] : connections_) {
        const bool reading = !draining && !c->read_closed && c->displaced.empty() &&
                             c->out.size() <= limits_.read_pause;
        const bool writing = !c->out.empty();
        output_waiting = output_waiting || writing;
        fds.push_back(
            {c->fd, static_cast<short>((reading ? POLLIN : 0) | (writing ? POLLOUT : 0)), 0});
        ids.push_back(id);
      }
    }
    // Stopping: the connections close once their output went out, or at the drain's end.
    if (draining && (!output_waiting || round >= *drain_until)) return;
    if (poll(fds.data(), fds.size(), draining ? 20 : 250) < 0 && errno != EINTR) return;
    if (fds[1].revents & POLLIN) {
      wake_pending_.store(false);  // before draining: a later wake() writes a new byte
      char drain[256];
      while (read(wake_pipe_[0], drain, sizeof drain) > 0) {
      }
    }
    if (!draining && (fds[0].revents & POLLIN)) accept_clients();
    done.clear();
    const auto now = Clock::now();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      Connection* c = nullptr;
      {
        const std::lock_guard lock(mutex_);
        const auto it = connections_.find(ids[i]);
        if (it != connections_.end()) c = it->second.get();
      }
      if (c == nullptr) continue;  // only this thread erases: the pointer stays valid below
      const short re = fds[i + 2].revents;
      if (re & POLLIN) read_from(ids[i], *c);
      if (re & POLLOUT) c->blocked = false;
      if (re & (POLLHUP | POLLERR)) {
        const std::lock_guard lock(mutex_);
        if (c->closing.empty()) c->closing = "the client is gone";
      }
      flush(*c, now);
      if (finished(*c, now)) done.push_back(ids[i]);
    }
    for (ConnectionId id : done) close_connection(id);
  }
}

}  // namespace shake::daemon
