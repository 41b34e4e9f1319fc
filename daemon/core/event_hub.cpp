#include "daemon/core/event_hub.hpp"

#include <vector>

#include "daemon/protocol/replies.hpp"

namespace shake::daemon {

void EventHub::subscribe(ConnectionId id) {
  const std::lock_guard lock(mutex_);
  ids_.insert(id);
}

void EventHub::unsubscribe(ConnectionId id) {
  const std::lock_guard lock(mutex_);
  ids_.erase(id);
}

std::size_t EventHub::subscribers() const {
  const std::lock_guard lock(mutex_);
  return ids_.size();
}

void EventHub::publish(const std::string& kind, nlohmann::json body) {
  std::vector<ConnectionId> ids;
  {
    const std::lock_guard lock(mutex_);
    ids.assign(ids_.begin(), ids_.end());
  }
  if (ids.empty() || server_ == nullptr) return;
  server_->send_all(ids, protocol::event_line(kind, std::move(body)));
}

}  // namespace shake::daemon
