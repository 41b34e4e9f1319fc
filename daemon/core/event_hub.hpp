// Subscribed connections and the events they get: state changes, run progress, iteration
// results, job ends, faults. Any thread may publish; lines go out through the socket
// server's queues, so a slow client never holds up the publisher.
#pragma once

#include <mutex>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/lib/socket_server.hpp"

namespace shake::daemon {

class EventHub {
 public:
  void attach(SocketServer* server) { server_ = server; }
  void subscribe(ConnectionId id);
  void unsubscribe(ConnectionId id);
  /// {"event": kind, ...body} to every subscriber.
  void publish(const std::string& kind, nlohmann::json body);
  [[nodiscard]] std::size_t subscribers() const;

 private:
  SocketServer* server_ = nullptr;
  mutable std::mutex mutex_;
  std::set<ConnectionId> ids_;
};

}  // namespace shake::daemon
