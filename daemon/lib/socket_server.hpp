// The operator socket: a Unix stream socket serving JSON lines to many clients at once.
//
// One thread (run()) polls the listening socket, every connection and a wake-up pipe. Lines
// are framed (line_framer.hpp), checked for size and UTF-8, and handed to the handler with
// the peer's credentials (SO_PEERCRED, SO_PEERGROUPS), which parses them (daemon/protocol). The handler may answer at once or later: any thread may
// queue output for a connection with send(); the poll thread writes it out. A client that
// disconnects just disappears; nothing it sent half-way has any effect.
#pragma once

#include <sys/types.h>

#include <atomic>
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

class SocketServer {
 public:
  /// Called on the poll thread for each framed, valid UTF-8 line. Return a reply line to send
  /// at once, or nothing when the reply will come later through send_reply().
  using Handler = std::function<std::optional<std::string>(ConnectionId, const PeerCredentials&,
                                                           std::string_view)>;
  /// Called on the poll thread when a connection closes.
  using CloseHandler = std::function<void(ConnectionId)>;

  /// Binds and listens (mode 0660, `group` when not empty); throws std::runtime_error.
  SocketServer(std::string path, const std::string& group, Handler handler,
               CloseHandler on_close = {});
  ~SocketServer();
  SocketServer(const SocketServer&) = delete;
  SocketServer& operator=(const SocketServer&) = delete;

  /// Serves until stop(); returns when stopped.
  void run();
  /// Any thread.
  void stop();
  /// Any thread: queue `line` (ending in '\n') for the connection; false if it is gone.
  bool send(ConnectionId id, std::string line);
  /// Any thread: the deferred reply to a request whose handler returned nothing.
  bool send_reply(ConnectionId id, std::string line);
  /// Any thread: a streaming connection (subscribe, monitor) stays open after the client
  /// shut its sending side (e.g. `socat` at the end of its input), until its streams end
  /// (each true is matched by a false; a subscription lasts until the client goes).
  void set_streaming(ConnectionId id, bool streaming);
  /// Any thread: queue `line` for every connection in `ids`.
  void send_all(const std::vector<ConnectionId>& ids, const std::string& line);
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct Connection {
    int fd = -1;
    PeerCredentials peer;
    LineFramer framer;
    std::string out;           ///< guarded by mutex_
    int pending_replies = 0;   ///< deferred replies still owed (guarded by mutex_)
    bool read_closed = false;  ///< the client shut its sending side; answer, then close
    int streams = 0;           ///< open streams keep a read-closed connection (mutex_)
    bool closing = false;
  };

  void accept_clients();
  void read_from(ConnectionId id, Connection& c);
  void handle_line(ConnectionId id, Connection& c, const FramedLine& line);
  void flush(Connection& c);
  void close_connection(ConnectionId id);
  void wake();

  std::string path_;
  Handler handler_;
  CloseHandler on_close_;
  int listen_fd_ = -1;
  int wake_pipe_[2] = {-1, -1};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;  ///< connections_ and their output buffers
  std::map<ConnectionId, std::unique_ptr<Connection>> connections_;
  ConnectionId next_id_ = 1;
};

}  // namespace shake::daemon
