#include "daemon/web/daemon_link.hpp"

#include <spdlog/spdlog.h>

namespace shake::web {

namespace asio = boost::asio;
using asio::local::stream_protocol;

DaemonLink::DaemonLink(asio::io_context& io, std::string socket_path, std::string name)
    : socket_(io), path_(std::move(socket_path)), name_(std::move(name)) {}

void DaemonLink::connect(std::function<void(const std::string&)> done) {
  auto self = shared_from_this();
  socket_.async_connect(stream_protocol::endpoint(path_),
                        [self, done = std::move(done)](const boost::system::error_code& ec) {
                          if (ec) {
                            done(self->path_ + ": " + ec.message());
                            return;
                          }
                          self->open_ = true;
                          self->read_next();
                          done("");
                        });
}

void DaemonLink::send(nlohmann::json request, ReplyHandler reply) {
  if (!open_) {
    if (reply) {
      reply({{"ok", false},
             {"error",
              {{"code", "console_link_closed"}, {"message", "the daemon is not connected"}}}});
    }
    return;
  }
  const std::int64_t id = next_id_++;
  request["id"] = id;
  if (reply) waiting_[id] = std::move(reply);
  out_.push_back(request.dump() + "\n");
  write_next();
}

void DaemonLink::write_next() {
  if (writing_ || out_.empty() || !open_) return;
  writing_ = true;
  auto self = shared_from_this();
  asio::async_write(socket_, asio::buffer(out_.front()),
                    [self](const boost::system::error_code& ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) {
                        self->fail(ec.message());
                        return;
                      }
                      self->out_.pop_front();
                      self->write_next();
                    });
}

void DaemonLink::read_next() {
  // Reads what is there and handles every whole line in it, then erases them at once: a burst
  // of monitor samples costs one pass over the buffer, not one per line.
  const std::size_t kept = in_.size();
  if (kept >= kMaxLine) {
    fail("the daemon sent a line over " + std::to_string(kMaxLine) + " bytes");
    return;
  }
  in_.resize(kept + kReadChunk);
  auto self = shared_from_this();
  socket_.async_read_some(
      asio::buffer(in_.data() + kept, kReadChunk),
      [self, kept](const boost::system::error_code& ec, std::size_t n) {
        self->in_.resize(kept + n);
        if (ec) {
          self->fail(ec == asio::error::eof ? "the daemon closed the connection" : ec.message());
          return;
        }
        std::size_t start = 0;
        for (;;) {
          const auto end = self->in_.find('\n', start);
          if (end == std::string::npos) break;
          self->handle_line(std::string_view(self->in_).substr(start, end - start));
          start = end + 1;
          if (!self->open_) return;
        }
        self->in_.erase(0, start);
        self->read_next();
      });
}

void DaemonLink::handle_line(std::string_view line) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    spdlog::warn("{}: the daemon sent a line that is not a JSON object ({} bytes)", name_,
                 line.size());
    return;
  }
  if (const auto id = j.find("id"); id != j.end() && id->is_number_integer() && j.contains("ok")) {
    const auto it = waiting_.find(id->get<std::int64_t>());
    if (it != waiting_.end()) {
      ReplyHandler h = std::move(it->second);
      waiting_.erase(it);
      h(j);
    }
    return;
  }
  if (on_line_) on_line_(j);
}

void DaemonLink::fail(const std::string& why) {
  if (!open_) return;
  open_ = false;
  boost::system::error_code ignored;
  socket_.close(ignored);
  auto waiting = std::move(waiting_);
  waiting_.clear();
  out_.clear();
  for (auto& [id, h] : waiting) {
    h({{"ok", false},
       {"error",
        {{"code", "console_link_closed"}, {"message", "the daemon connection closed: " + why}}}});
  }
  if (on_closed_) on_closed_(why);
}

void DaemonLink::close() {
  fail("closed by the console");
}

}  // namespace shake::web
