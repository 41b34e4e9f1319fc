#include "daemon/lib/line_framer.hpp"

namespace shake::daemon {

void LineFramer::feed(std::string_view bytes, std::vector<FramedLine>& out) {
  while (!bytes.empty()) {
    const auto newline = bytes.find('\n');
    const std::string_view chunk = bytes.substr(0, newline);
    if (!discarding_) {
      if (partial_.size() + chunk.size() > max_bytes_) {
        discarding_ = true;
        partial_.clear();
        out.push_back({std::string(), true});
      } else {
        partial_.append(chunk);
      }
    }
    if (newline == std::string_view::npos) return;
    if (!discarding_) {
      if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
      out.push_back({std::move(partial_), false});
    }
    partial_.clear();
    discarding_ = false;
    bytes.remove_prefix(newline + 1);
  }
}

void LineFramer::finish(std::vector<FramedLine>& out) {
  if (!discarding_ && !partial_.empty()) {
    if (partial_.back() == '\r') partial_.pop_back();
    if (!partial_.empty()) out.push_back({std::move(partial_), false});
  }
  partial_.clear();
  discarding_ = false;
}

}  // namespace shake::daemon
