// shaketable-web's command line: the daemon's socket, where to listen, who may log in.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace shake::web {

struct ListenAddress {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;
  /// 127.0.0.0/8, ::1 or localhost: reachable from this machine only (and an SSH tunnel).
  [[nodiscard]] bool loopback() const;
  /// host:port as a browser writes it in the Host header ([v6]:port).
  [[nodiscard]] std::string authority() const;
};

struct WebOptions {
  std::string socket;  ///< the daemon's socket
  ListenAddress listen;
  bool public_bind = false;        ///< --public: a non-loopback --listen is allowed
  std::string password_hash_file;  ///< crypt(3) hash of an operator password, one line
  std::string shakectl;            ///< shakectl for `report` (default: beside this program)
  double status_period_s = 0.25;   ///< how often the page's status is refreshed
  double scope_rate_hz = 100;      ///< envelope buckets per second of rig time
};

/// "HOST:PORT", "[V6]:PORT" or ":PORT" (the default host); nullopt with `error` set otherwise.
std::optional<ListenAddress> parse_listen(const std::string& text, std::string& error);

/// The options, or the message to print (usage errors), or the help text (`help` true).
struct ParsedOptions {
  std::optional<WebOptions> options;
  std::string message;
  bool help = false;
};
ParsedOptions parse_web_options(const std::vector<std::string>& args);

}  // namespace shake::web
