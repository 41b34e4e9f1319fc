#include "daemon/core/event_hub.hpp"

#include <vector>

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

void EventHub::publish_line(const std::string& line) {
  std::vector<ConnectionId> ids;
  {
    const std::lock_guard lock(mutex_);
    ids.assign(ids_.begin(), ids_.end());
  }
  if (ids.empty() || server_ == nullptr) return;
  server_->send_all(ids, line);
}

}  // namespace shake::daemon
