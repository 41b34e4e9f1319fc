// The operator protocol: one JSON object per line each way.
//
// Request  {"id": <any JSON>, "cmd": "<name>", <fields of that command>}
// Reply    {"id": <same>, "ok": true, ...}  or
//          {"id": <same>, "ok": false, "error": {"code": "<code>", "message": "<text>"}}
// Exactly one reply per request line. A request is checked against its command's field
// specification before anything happens: unknown command, unknown/missing/mistyped field or a
// value outside its choices is an error reply, and nothing changes.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace shake::daemon {

using json = nlohmann::json;

enum class FieldType { String, Number, Integer, Boolean, StringList, Object };

struct FieldSpec {
  const char* name;
  FieldType type;
  bool required;
  std::vector<std::string> choices;  ///< allowed values of a String field; empty: any
  const char* help;
};

struct CommandSpec {
  const char* name;
  bool moves_table;  ///< needs motion permission (configured users/groups, root)
  std::vector<FieldSpec> fields;
  const char* help;
};

/// Every command the daemon understands, with its fields (the protocol reference).
const std::vector<CommandSpec>& command_specs();
const CommandSpec* find_command(std::string_view name);

struct Request {
  json id;
  std::string cmd;
  json args;  ///< the whole request object (fields validated against spec)
  const CommandSpec* spec = nullptr;
};

struct ProtocolError {
  std::string code;
  std::string message;
};

struct ParsedRequest {
  json id;  ///< null when the line had no readable id
  std::variant<Request, ProtocolError> result;
};

/// Validates one received line (already framed, already size-checked).
ParsedRequest parse_request(std::string_view line);

std::string reply_ok(const json& id, json body = json::object());
std::string reply_error(const json& id, const std::string& code, const std::string& message);
/// An event line on a subscribed connection: {"event": kind, ...}.
std::string event_line(const std::string& kind, json body);

}  // namespace shake::daemon
