// The console's HTTP and WebSocket server (Boost.Beast), on the hub's io_context: the page and
// its files, the JSON API (session, login, command, campaigns), campaign reports, and /ws,
// the page's live feed.
#pragma once

#include <boost/asio.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "daemon/web/console_hub.hpp"
#include "daemon/web/sessions.hpp"
#include "daemon/web/web_options.hpp"

namespace shake::web {

struct ServerContext {
  boost::asio::io_context& io;
  const WebOptions& options;
  ConsoleHub& hub;
  Sessions& sessions;
  std::string password_hash;  ///< empty: no password login
  ListenAddress bound;        ///< the address actually listened on (port 0 resolved)
};

class WebServer {
 public:
  explicit WebServer(ServerContext& ctx);
  /// Binds and listens; returns the port (the one the kernel chose for port 0). Throws
  /// boost::system::system_error when the address cannot be bound.
  std::uint16_t listen();

 private:
  void accept();
  ServerContext& ctx_;
  boost::asio::ip::tcp::acceptor acceptor_;
};

/// Starts one HTTP connection (defined in http_session.cpp).
void start_http_session(ServerContext& ctx, boost::asio::ip::tcp::socket socket);

}  // namespace shake::web
