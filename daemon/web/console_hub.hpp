// The console's state and its daemon connections: status polled, events subscribed, the live
// scopes' monitor streams, the campaign's iterations as they come, the past campaigns of the
// data directory; and the browsers it all goes out to, each with a bounded queue. One thread
// (the io_context's): no locks.
#pragma once

#include <boost/asio.hpp>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "daemon/web/daemon_link.hpp"
#include "daemon/web/scope_envelope.hpp"
#include "daemon/web/sessions.hpp"
#include "daemon/web/web_options.hpp"

namespace shake::web {

/// How a message may be treated by a client that reads slowly.
enum class Delivery {
  Reliable,   ///< events, replies: never dropped (a client that lets them pile up is closed)
  Latest,     ///< status: only the newest one waiting is kept
  Droppable,  ///< scope frames: dropped, and counted, past the client's bound
};

/// A browser's WebSocket, as the hub sees it.
class ClientSink {
 public:
  virtual ~ClientSink() = default;
  virtual void deliver(const std::shared_ptr<const std::string>& message, Delivery how) = 0;
  [[nodiscard]] virtual bool wants_actuators() const = 0;
  /// What its queue holds and has dropped ({peer, role, queued_bytes, dropped_frames, ...}).
  [[nodiscard]] virtual nlohmann::json stats() const = 0;
};

class ConsoleHub {
 public:
  static constexpr std::size_t kRecentEvents = 200;
  static constexpr std::size_t kMaxIterations = 1000;

  ConsoleHub(boost::asio::io_context& io, const WebOptions& options);
  /// Connects to the daemon (and keeps reconnecting while it is away).
  void start();

  void attach(ClientSink* c);
  void detach(ClientSink* c);
  /// A client's wish for the actuators' scopes changed.
  void actuators_interest_changed();

  /// What a page gets when it connects: the status, recent events, the campaign's iterations
  /// so far, the past campaigns and what this session may do.
  [[nodiscard]] nlohmann::json hello(const Session& s) const;
  [[nodiscard]] const nlohmann::json& status() const { return status_; }
  /// The daemon says the console's user may move the table (status.client.motion).
  [[nodiscard]] bool console_may_move() const;
  [[nodiscard]] bool daemon_connected() const { return control_ && control_->open(); }
  [[nodiscard]] std::string data_dir() const;
  [[nodiscard]] const nlohmann::json& campaigns() const { return campaigns_; }
  void refresh_campaigns();

  /// Sends a checked command to the daemon; `done` gets the daemon's reply. Every reply also
  /// goes to every page ({"type": "reply"}), so that the whole control room sees it.
  void command(nlohmann::json body, const std::string& who,
               std::function<void(const nlohmann::json&)> done);

  /// Every page's queue, and the scopes' losses: the console's own health (GET /api/stats).
  [[nodiscard]] nlohmann::json stats() const;

 private:
  struct ScopeLink {
    std::shared_ptr<DaemonLink> link;
    std::unique_ptr<ScopeEnvelope> envelope;
  };
  void connect_control();
  void connect_events();
  void poll_status();
  void on_event(const nlohmann::json& e);
  void open_scope(ScopeLink& s, const std::string& name, std::vector<std::string> signals);
  void close_scope(ScopeLink& s);
  void update_scopes();
  void flush_scopes();
  void broadcast(const nlohmann::json& message, Delivery how);
  void schedule(std::chrono::milliseconds after, std::function<void()> f);

  boost::asio::io_context& io_;
  WebOptions options_;
  std::shared_ptr<DaemonLink> control_;
  std::shared_ptr<DaemonLink> events_;
  ScopeLink channels_;
  ScopeLink actuators_;
  nlohmann::json status_ = nlohmann::json::object();
  std::deque<nlohmann::json> recent_;
  nlohmann::json iterations_ = nlohmann::json::array();  ///< of the campaign running or last
  nlohmann::json campaigns_ = nlohmann::json::array();
  std::set<ClientSink*> clients_;
  bool status_in_flight_ = false;
  bool connecting_ = false;
  std::string daemon_error_;
  boost::asio::steady_timer status_timer_;
  boost::asio::steady_timer scope_timer_;
};

}  // namespace shake::web
