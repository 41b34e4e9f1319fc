#include "daemon/protocol/replies.hpp"

namespace shake::protocol {
namespace {

std::string line_of(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace

std::string reply_ok(const json& id, json body) {
  json reply = std::move(body);
  if (!reply.is_object()) reply = json{{"result", reply}};
  reply["id"] = id;
  reply["ok"] = true;
  return line_of(reply);
}

std::string reply_error(const json& id, const Error& error, json body) {
  json reply = std::move(body);
  if (!reply.is_object()) reply = json::object();
  reply["id"] = id;
  reply["ok"] = false;
  reply["error"] = error_detail(error);
  return line_of(reply);
}

std::string event_line(const std::string& kind, json body) {
  json line = std::move(body);
  line["event"] = kind;
  return line_of(line);
}

ErrorDetail error_detail(const Error& error) {
  return {error_code_name(error.code), error.message};
}

bool is_reply(const json& line) {
  return line.is_object() && line.contains("ok");
}

std::optional<std::string> event_name(const json& line) {
  if (!line.is_object()) return std::nullopt;
  const auto it = line.find("event");
  if (it == line.end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

}  // namespace shake::protocol
