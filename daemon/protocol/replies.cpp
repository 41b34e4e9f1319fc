#include "daemon/protocol/replies.hpp"

namespace shake::protocol {
namespace {

std::string line_of(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace

namespace line_detail {

std::string ok_line(const json& id, json body) {
  body["id"] = id;
  body["ok"] = true;
  return line_of(body);
}

std::string error_line(const json& id, const Error& error, json body) {
  body["id"] = id;
  body["ok"] = false;
  body["error"] = error_detail(error);
  return line_of(body);
}

std::string event_line(const char* kind, json body) {
  body["event"] = kind;
  return line_of(body);
}

}  // namespace line_detail

std::string reply_error(const json& id, const Error& error) {
  return line_detail::error_line(id, error, json::object());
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
