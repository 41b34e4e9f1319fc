// What the console accepts of a browser, as pure functions (tested without a socket): the Host
// and Origin a request must carry, cookies, and which daemon commands a session may send.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/web/sessions.hpp"
#include "daemon/web/web_options.hpp"

namespace shake::web {

/// Bounds on what a browser sends (a request line and headers, a body, a WebSocket message).
inline constexpr std::size_t kMaxHeaderBytes = 8 * 1024;
inline constexpr std::size_t kMaxBodyBytes = 16 * 1024;
inline constexpr std::size_t kMaxWsMessageBytes = 4 * 1024;

/// The Host header names this console (DNS rebinding: a foreign name pointed at 127.0.0.1 is
/// refused): its listen authority, or localhost / 127.0.0.1 / [::1] with its port when it
/// listens on loopback.
bool host_allowed(std::string_view host, const ListenAddress& listen);
/// A WebSocket handshake or a state-changing request comes from the console's own page: an
/// Origin of http://<the request's Host>. A missing Origin is refused for WebSockets (every
/// browser sends one) and allowed for plain requests (then the CSRF token decides).
bool origin_allowed(std::optional<std::string_view> origin, std::string_view host, bool websocket);
/// The value of cookie `name` in a Cookie header, if there.
std::optional<std::string> cookie_value(std::string_view header, std::string_view name);
/// The query parameter `name` of a request target, if there (no percent-decoding: tokens are hex).
std::optional<std::string> query_value(std::string_view target, std::string_view name);
/// The target without its query, for routing.
std::string_view target_path(std::string_view target);
/// The target as logged: a token's value replaced by "...".
std::string redact(std::string_view target);

/// Who the daemon's rule lets send each command: anyone (stop, abort) or motion users.
enum class CommandAccess { Anyone, Motion, Refused };
/// The access a daemon command needs through the console; Refused for what the page never
/// sends (subscribe, monitor: the console's own streams; status: it has it).
CommandAccess command_access(std::string_view cmd);

/// Checks a browser's command against its session: a JSON object with a string `cmd` the
/// console forwards, no `id` (the console numbers requests), and the motion rule. Returns the
/// reason it is refused (and the HTTP status), or nullopt.
struct Refusal {
  int status = 403;
  std::string message;
};
std::optional<Refusal> check_command(const nlohmann::json& body, Role role, bool console_may_move);

}  // namespace shake::web
