#include "daemon/web/ws_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/beast/websocket.hpp>
#include <deque>

#include "daemon/web/request_rules.hpp"

namespace shake::web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using nlohmann::json;

namespace {

class WsSession final : public ClientSink, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(ServerContext& ctx, beast::tcp_stream stream, Session session, std::string peer)
      : ctx_(ctx), ws_(std::move(stream)), session_(std::move(session)), peer_(std::move(peer)) {}

  ~WsSession() override { ctx_.hub.detach(this); }
  WsSession(const WsSession&) = delete;
  WsSession& operator=(const WsSession&) = delete;

  void start(http::request<http::string_body> request) {
    beast::get_lowest_layer(ws_).expires_never();
    // A fixed kernel send buffer (the kernel doubles it): what a tab cannot take piles up in
    // this session's queue, where it is bounded and counted, not in up to 4 MB of socket
    // buffer autotuned per tab.
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(
        asio::socket_base::send_buffer_size(static_cast<int>(kWsSocketBuffer)), ignored);
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    // A tab that answers no ping for this long is gone (or stopped reading): closed.
    t.idle_timeout = std::chrono::seconds(30);
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(kMaxWsMessageBytes);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "shaketable-web"); }));
    auto self = shared_from_this();
    ws_.async_accept(request, [self](beast::error_code ec) {
      if (ec) {
        spdlog::info("{}: WebSocket handshake failed: {}", self->peer_, ec.message());
        return;
      }
      spdlog::info("{}: live feed opened ({} session {})", self->peer_,
                   role_name(self->session_.role), self->session_.short_id());
      self->attached_ = true;
      self->ctx_.hub.attach(self.get());
      self->deliver(
          std::make_shared<const std::string>(self->ctx_.hub.hello(self->session_).dump()),
          Delivery::Reliable);
      self->read();
    });
  }

  void deliver(const std::shared_ptr<const std::string>& message, Delivery how) override {
    if (closing_) return;
    const bool is_status = how == Delivery::Latest;
    const bool droppable = how == Delivery::Droppable;
    if (droppable && queued_ > kWsDroppableBytes) {
      ++dropped_;
      ++dropped_total_;
      return;
    }
    if (is_status && pending_status_ >= 0) {
      // Only the latest status waits: replace the one queued and not yet being written.
      auto& slot = queue_[static_cast<std::size_t>(pending_status_)];
      queued_ = queued_ - slot.text->size() + message->size();
      slot.text = message;
      return;
    }
    if (!droppable && !is_status && queued_ > kWsReliableBytes) {
      spdlog::warn("{}: the page reads too slowly ({} bytes waiting): closed", peer_, queued_);
      close();
      return;
    }
    queue_.push_back({message, is_status});
    if (is_status) pending_status_ = static_cast<int>(queue_.size()) - 1;
    queued_ += message->size();
    write_next();
  }

  [[nodiscard]] bool wants_actuators() const override { return actuators_; }
  [[nodiscard]] json stats() const override {
    return {{"peer", peer_},
            {"role", role_name(session_.role)},
            {"session", session_.short_id()},
            {"queued_bytes", queued_},
            {"queued_messages", queue_.size()},
            {"dropped_frames", dropped_total_},
            {"actuators", actuators_}};
  }

 private:
  struct Item {
    std::shared_ptr<const std::string> text;
    bool status = false;
  };

  void write_next() {
    if (writing_ || queue_.empty() || closing_) return;
    writing_ = true;
    if (pending_status_ == 0) pending_status_ = -1;  // being written: no longer replaceable
    auto self = shared_from_this();
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front().text), [self](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) {
        self->close();
        return;
      }
      self->queued_ -= self->queue_.front().text->size();
      self->queue_.pop_front();
      if (self->pending_status_ > 0) --self->pending_status_;
      if (self->dropped_ != 0 && self->queued_ < kWsDroppableBytes / 2) {
        const json note{{"type", "dropped"}, {"frames", self->dropped_}};
        self->dropped_ = 0;
        self->deliver(std::make_shared<const std::string>(note.dump()), Delivery::Reliable);
      }
      self->write_next();
    });
  }

  void read() {
    auto self = shared_from_this();
    ws_.async_read(in_, [self](beast::error_code ec, std::size_t) {
      if (ec) {
        if (ec != websocket::error::closed) {
          spdlog::info("{}: live feed closed: {}", self->peer_, ec.message());
        }
        self->close();
        return;
      }
      const std::string text = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      const json msg = json::parse(text, nullptr, false);
      if (msg.is_object() && msg.contains("actuators") && msg["actuators"].is_boolean()) {
        self->actuators_ = msg["actuators"].get<bool>();
        self->ctx_.hub.actuators_interest_changed();
      }
      self->read();
    });
  }

  void close() {
    if (closing_) return;
    closing_ = true;
    if (attached_) ctx_.hub.detach(this);
    attached_ = false;
    queue_.clear();
    queued_ = 0;
    beast::get_lowest_layer(ws_).cancel();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  }

  ServerContext& ctx_;
  websocket::stream<beast::tcp_stream> ws_;
  Session session_;
  std::string peer_;
  beast::flat_buffer in_;
  std::deque<Item> queue_;
  std::size_t queued_ = 0;
  int pending_status_ = -1;    ///< index in queue_ of the status that may still be replaced
  std::uint64_t dropped_ = 0;  ///< since the page was last told
  std::uint64_t dropped_total_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  bool attached_ = false;
  bool actuators_ = false;
};

}  // namespace

void start_ws_session(ServerContext& ctx, beast::tcp_stream stream,
                      http::request<http::string_body> request, const Session& session,
                      std::string peer) {
  std::make_shared<WsSession>(ctx, std::move(stream), session, std::move(peer))
      ->start(std::move(request));
}

}  // namespace shake::web
