// Reply and event lines: one JSON object per line, ending in '\n'.
//
// Reply  {"id": <same>, "ok": true, ...}  or
//        {"id": <same>, "ok": false, "error": {"code": "<code>", "message": "<text>"}, ...}
// Event  {"event": "<kind>", ...} on a subscribed or monitoring connection.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "daemon/protocol/error_code.hpp"

namespace shake::protocol {

using json = nlohmann::json;

std::string reply_ok(const json& id, json body = json::object());
/// `body` fields go beside the error (e.g. a campaign's folder when it diverged).
std::string reply_error(const json& id, const Error& error, json body = json::object());
std::string event_line(const std::string& kind, json body);

}  // namespace shake::protocol
