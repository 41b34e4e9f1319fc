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
  reply["error"] = {{"code", error_code_name(error.code)}, {"message", error.message}};
  return line_of(reply);
}

std::string event_line(const std::string& kind, json body) {
  json line = std::move(body);
  line["event"] = kind;
  return line_of(line);
}

}  // namespace shake::protocol
