#include "daemon/web/request_rules.hpp"

#include <array>

namespace shake::web {
namespace {

bool iequal(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

}  // namespace

bool host_allowed(std::string_view host, const ListenAddress& listen) {
  if (iequal(host, listen.authority())) return true;
  if (!listen.loopback()) return false;
  const std::string port = ":" + std::to_string(listen.port);
  for (const char* name : {"localhost", "127.0.0.1", "[::1]"}) {
    if (iequal(host, std::string(name) + port)) return true;
  }
  return false;
}

bool origin_allowed(std::optional<std::string_view> origin, std::string_view host, bool websocket) {
  if (!origin) return !websocket;
  return iequal(*origin, "http://" + std::string(host));
}

std::optional<std::string> cookie_value(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view pair = header.substr(0, semi);
    header = semi == std::string_view::npos ? std::string_view{} : header.substr(semi + 1);
    while (!pair.empty() && pair.front() == ' ') pair.remove_prefix(1);
    const auto eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == name) {
      return std::string(pair.substr(eq + 1));
    }
  }
  return std::nullopt;
}

std::optional<std::string> query_value(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name) {
      return eq == std::string_view::npos ? std::string{} : std::string(pair.substr(eq + 1));
    }
  }
  return std::nullopt;
}

std::string_view target_path(std::string_view target) {
  return target.substr(0, target.find('?'));
}

std::string redact(std::string_view target) {
  const auto token = query_value(target, "token");
  if (!token || token->empty()) return std::string(target);
  std::string out(target);
  const auto at = out.find("token=" + *token);
  out.replace(at + 6, token->size(), "...");
  return out;
}

CommandAccess command_access(std::string_view cmd) {
  if (cmd == "stop" || cmd == "abort") return CommandAccess::Anyone;
  static constexpr std::array<std::string_view, 10> kMotion{
      "hydraulics", "identify", "play",     "iterate",  "campaign",
      "set",        "reset",    "load-frf", "save-frf", "load-reference"};
  for (const auto m : kMotion) {
    if (cmd == m) return CommandAccess::Motion;
  }
  return CommandAccess::Refused;
}

std::optional<Refusal> check_command(const nlohmann::json& body, Role role, bool console_may_move) {
  if (!body.is_object()) return Refusal{400, "a command is a JSON object"};
  const auto cmd = body.find("cmd");
  if (cmd == body.end() || !cmd->is_string()) {
    return Refusal{400, "a command needs \"cmd\", a string"};
  }
  if (body.contains("id")) return Refusal{400, "\"id\" is the console's: leave it out"};
  const auto name = cmd->get<std::string>();
  switch (command_access(name)) {
    case CommandAccess::Anyone:
      return std::nullopt;
    case CommandAccess::Refused:
      return Refusal{400, "'" + name + "' is not a command the console sends"};
    case CommandAccess::Motion:
      break;
  }
  if (!console_may_move) {
    return Refusal{403, "'" + name +
                            "' moves the table or decides what it plays, and the console's "
                            "user is not a motion user of the daemon"};
  }
  if (role != Role::Operator) {
    return Refusal{403, "'" + name +
                            "' needs an operator: log in with the token the console printed "
                            "at start (or the configured password)"};
  }
  return std::nullopt;
}

}  // namespace shake::web
