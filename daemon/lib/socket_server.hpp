// The operator socket: a Unix stream socket serving JSON lines to many clients at once.
//
// One thread (run()) polls the listening socket, every connection and a wake-up pipe. Lines
// are framed (line_framer.hpp), checked for size and UTF-8, and handed to the handler with
// the peer's credentials (SO_PEERCRED, SO_PEERGROUPS), which parses them (daemon/protocol). The
// handler may answer at once or later: any thread may queue output for a connection with send();
// the poll thread writes it out. A client that disconnects just disappears; nothing it sent
// half-way has any effect.
//
// Nothing a client does makes the daemon grow without bound or slows the other clients
// (SocketLimits): every queue is capped. Streams ask stream_room() before they queue samples
// and count what does not fit as lost; a reply or event that would pass the cap closes the
// connection instead (it is never dropped silently); requests are not read from a client
// that leaves its replies unread; a client that takes nothing for stall_timeout while output
// waits is disconnected. Each poll round does bounded work per connection. stop() lets the
// queued output go out (complete lines) before the connections close.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/lib/line_framer.hpp"
#include "daemon/lib/output_queue.hpp"

namespace shake::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::string user;                 ///< login name of uid, or the number
  std::vector<std::string> groups;  ///< primary and supplementary group names
  std::vector<gid_t> gids;          ///< the peer process's supplementary groups
  [[nodiscard]] std::string describe() const;
};

using ConnectionId = std::uint64_t;

struct SocketLimits {
  /// Queued bytes past which a stream's samples are refused (stream_room() is 0): about 0.4 s
  /// of the heaviest stream (45 signals at 1 kHz), on top of the kernel's socket buffer.
  std::size_t stream_budget = std::size_t{256} * 1024;
  /// A reply or event that would queue more than this closes the connection.
  std::size_t max_queued = std::size_t{1024} * 1024;
  /// Requests are not read from a connection with more than this queued (its replies wait).
  std::size_t read_pause = std::size_t{320} * 1024;
  /// Bytes read from one connection per poll round.
  std::size_t read_chunk = 4096;
  /// Connections at once, and per user (uid); who gets one when they are taken: admission.hpp
  /// (a refused or displaced connection gets a `too_many_connections` line, then closes).
  std::size_t max_connections = 128;
  std::size_t max_per_user = 16;
  /// A connection that sends no request line for this long after it opened is closed.
  std::chrono::milliseconds first_line_timeout{30000};
  /// Output waiting and not one byte taken for this long: the client is disconnected.
  std::chrono::milliseconds stall_timeout{5000};
  /// stop(): how long queued output may take to go out before the connections close.
  std::chrono::milliseconds drain_timeout{2000};
};

class SocketServer {
 public:
  /// Called on the poll thread for each framed, valid UTF-8 line. Return a reply line to send
  /// at once, or nothing when the reply will come later through send_reply().
  using Handler = std::function<std::optional<std::string>(ConnectionId, const PeerCredentials&,
                                                           std::string_view)>;
  /// Called on the poll thread when a connection closes.
  using CloseHandler = std::function<void(ConnectionId)>;

  /// Binds and listens (mode 0660 with `group`, 0600 without); throws std::runtime_error and
  /// then leaves no socket file.
  SocketServer(std::string path, const std::string& group, Handler handler,
               CloseHandler on_close = {}, SocketLimits limits = {});
  ~SocketServer();
  SocketServer(const SocketServer&) = delete;
  SocketServer& operator=(const SocketServer&) = delete;

  /// Serves until stop(); returns once the queued output went out (or drain_timeout passed).
  void run();
  /// Any thread: no new connections or requests; run() returns after the drain.
  void stop();
  /// Any thread: queue `lines` (complete, each ending in '\n') for the connection; false if it
  /// is gone, or was closed now because the lines would pass `max_queued`.
  bool send(ConnectionId id, std::string_view lines);
  /// Any thread: the deferred reply to a request whose handler returned nothing.
  bool send_reply(ConnectionId id, std::string_view line);
  /// Any thread: bytes a stream may queue for the connection before its samples are refused
  /// (0 when it is gone, closing, or its queue holds `stream_budget`).
  [[nodiscard]] std::size_t stream_room(ConnectionId id);
  /// Any thread: a streaming connection (subscribe, monitor) stays open after the client
  /// shut its sending side (e.g. `socat` at the end of its input), until its streams end
  /// (each true is matched by a false; a subscription lasts until the client goes).
  void set_streaming(ConnectionId id, bool streaming);
  /// Any thread: queue `line` for every connection in `ids`.
  void send_all(const std::vector<ConnectionId>& ids, std::string_view line);
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const SocketLimits& limits() const { return limits_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Connection {
    // the poll thread's own
    int fd = -1;
    PeerCredentials peer;
    LineFramer framer;
    bool read_closed = false;  ///< the client shut its sending side; answer, then close
    bool blocked = false;      ///< the kernel's buffer was full; wait for POLLOUT
    // guarded by mutex_
    OutputQueue out;
    Clock::time_point waiting_since{};  ///< output began waiting, or the client last took some
    /// What the kernel held unread for the client after our last look (SIOCOUTQ): the kernel
    /// taking our bytes is not the client reading them, a drop in this is.
    int kernel_unread = 0;
    int pending_replies = 0;  ///< deferred replies still owed
    int streams = 0;          ///< open streams keep a read-closed connection
    std::string closing;      ///< why it closes (not empty: closing)
    /// Displaced by another user's connection (admission.hpp): told why, closed once that
    /// line went out; no longer read nor counted.
    std::string displaced;
    Clock::time_point opened{};
    Clock::time_point last_request{};  ///< its last request line (opened: none yet)
    bool sent_request = false;
  };

  /// Queues `bytes` on `c` (mutex_ held); closes it instead when they would pass max_queued.
  bool queue_locked(Connection& c, std::string_view bytes, Clock::time_point now);
  void accept_clients();
  /// The connection of `uid` that makes room (no stream and no reply owed first, then the one
  /// whose last request is oldest), told why; mutex_ held.
  void displace_one_of(uid_t uid, Clock::time_point now);
  /// Marks the connections whose client has hung up as closing (mutex_ held); how many.
  std::size_t mark_hung_up_locked();
  void read_from(ConnectionId id, Connection& c);
  void handle_line(ConnectionId id, Connection& c, const FramedLine& line);
  void flush(Connection& c, Clock::time_point now);
  /// Marks `c` as served now if the kernel holds less unread for it than at the last look.
  void note_client_progress(Connection& c, Clock::time_point now);
  /// Whether the connection is done (closing, stalled, or read-closed with nothing owed).
  bool finished(Connection& c, Clock::time_point now);
  void close_connection(ConnectionId id);
  void wake();
  /// After bind: the socket's group and mode, then listen (throws, naming the cause).
  void restrict_and_listen(const std::string& group_name);

  std::string path_;
  Handler handler_;
  CloseHandler on_close_;
  SocketLimits limits_;
  int listen_fd_ = -1;
  dev_t socket_dev_ = 0;  ///< the socket file this server made: only that one is removed
  ino_t socket_ino_ = 0;
  void unlink_own_socket() const;
  int wake_pipe_[2] = {-1, -1};
  std::atomic<bool> stop_{false};
  std::atomic<bool> wake_pending_{false};  ///< a byte is in the wake pipe (one is enough)
  std::mutex mutex_;                       ///< connections_ and the guarded part of each Connection
  std::map<ConnectionId, std::unique_ptr<Connection>> connections_;
  ConnectionId next_id_ = 1;
};

}  // namespace shake::daemon
