// One connection to shaketabled's socket, as shakectl has: JSON lines each way. Requests get
// an id and their reply goes to the callback given with them; every other line (events,
// monitor samples) goes to the line handler. Asynchronous on the console's one io_context:
// nothing here ever waits for the daemon.
#pragma once

#include <boost/asio.hpp>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace shake::web {

class DaemonLink : public std::enable_shared_from_this<DaemonLink> {
 public:
  using ReplyHandler = std::function<void(const nlohmann::json& reply)>;
  using LineHandler = std::function<void(const nlohmann::json& line)>;
  using ClosedHandler = std::function<void(const std::string& why)>;
  /// The daemon's lines are at most 64 KiB; a monitor sample of 48 signals is about 600 bytes.
  static constexpr std::size_t kMaxLine = 1 << 20;
  static constexpr std::size_t kReadChunk = 64 * 1024;

  DaemonLink(boost::asio::io_context& io, std::string socket_path, std::string name);

  void on_line(LineHandler h) { on_line_ = std::move(h); }
  void on_closed(ClosedHandler h) { on_closed_ = std::move(h); }
  /// Connects; `done` gets "" or the reason it failed.
  void connect(std::function<void(const std::string& error)> done);
  /// Sends `request` with the next id; `reply` gets the daemon's reply (or, if the link
  /// closes first, {"ok": false, "error": {"code": "console_link_closed", ...}}).
  void send(nlohmann::json request, ReplyHandler reply);
  void close();
  [[nodiscard]] bool open() const { return open_; }

 private:
  void read_next();
  void handle_line(std::string_view line);
  void write_next();
  void fail(const std::string& why);

  boost::asio::local::stream_protocol::socket socket_;
  std::string path_;
  std::string name_;
  std::string in_;
  std::deque<std::string> out_;
  std::map<std::int64_t, ReplyHandler> waiting_;
  std::int64_t next_id_ = 1;
  bool open_ = false;
  bool writing_ = false;
  LineHandler on_line_;
  ClosedHandler on_closed_;
};

}  // namespace shake::web
