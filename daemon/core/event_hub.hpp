// Subscribed connections and the events they get: state changes, run progress, iteration
// results, job ends, faults. Any thread may publish; lines go out through the socket
// server's queues, so a slow client never holds up the publisher.
#pragma once

#include <mutex>
#include <set>
#include <string>

#include "daemon/lib/socket_server.hpp"
#include "daemon/protocol/replies.hpp"

namespace shake::daemon {

class EventHub {
 public:
  void attach(SocketServer* server) { server_ = server; }
  void subscribe(ConnectionId id);
  void unsubscribe(ConnectionId id);
  /// {"event": E::kEvent, ...its fields} to every subscriber.
  template <protocol::Event E>
  void publish(const E& event) {
    if (subscribers() > 0) publish_line(protocol::event_line(event));
  }
  [[nodiscard]] std::size_t subscribers() const;

 private:
  void publish_line(const std::string& line);

  SocketServer* server_ = nullptr;
  mutable std::mutex mutex_;
  std::set<ConnectionId> ids_;
};

}  // namespace shake::daemon
