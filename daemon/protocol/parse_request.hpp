// One received line (framed, size-checked) -> a typed request, or the error to reply with.
//
// Request  {"id": <any JSON>, "cmd": "<name>", <fields of that command>}
// Checked against the command table before anything happens: an unknown command, an unknown,
// missing or mistyped field, a value outside its choices or range (integers before they are
// narrowed, numbers finite) is an error, and nothing changes.
#pragma once

#include <string_view>
#include <variant>

#include "daemon/protocol/error_code.hpp"
#include "daemon/protocol/requests.hpp"

namespace shake::protocol {

struct ParsedRequest {
  json id;  ///< null when the request had none
  const CommandSpec* spec = nullptr;
  Request request;
  StateSet allowed;        ///< where it may run: the command's, narrowed by a chosen value
  const char* needs = "";  ///< what to do first when refused in the present state
};

struct ParseResult {
  json id;  ///< null when the line had no readable id
  std::variant<ParsedRequest, Error> result;
};

ParseResult parse_request(std::string_view line);

/// Why `request` may not run in `state`, or nothing.
std::optional<Error> state_refusal(const ParsedRequest& request, DaemonState state);

}  // namespace shake::protocol
