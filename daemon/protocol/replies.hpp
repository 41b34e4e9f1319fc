// Reply and event lines: one JSON object per line, ending in '\n', made from the typed bodies
// (reply_types.hpp, event_types.hpp) only.
//
// Reply  {"id": <same>, "ok": true, ...}  or
//        {"id": <same>, "ok": false, "error": {"code": "<code>", "message": "<text>"}, ...}
// Event  {"event": "<kind>", ...} on a subscribed or monitoring connection.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/protocol/error_code.hpp"
#include "daemon/protocol/reply_envelope.hpp"
#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

using json = nlohmann::json;

namespace line_detail {
std::string ok_line(const json& id, json body);
std::string error_line(const json& id, const Error& error, json body);
std::string event_line(const char* kind, json body);
}  // namespace line_detail

template <Described T>
std::string reply_ok(const json& id, const T& body) {
  return line_detail::ok_line(id, encode(body));
}
/// `body` goes beside the error (e.g. a campaign's folder when it diverged).
template <Described T>
std::string reply_error(const json& id, const Error& error, const T& body) {
  return line_detail::error_line(id, error, encode(body));
}
std::string reply_error(const json& id, const Error& error);
template <Event T>
std::string event_line(const T& event) {
  return line_detail::event_line(T::kEvent, encode(event));
}

/// The error's code and message as a reply carries them.
ErrorDetail error_detail(const Error& error);

/// A line a client read is a reply (it has "ok"), or an event of this kind ("event"), or
/// neither.
bool is_reply(const json& line);
std::optional<std::string> event_name(const json& line);

}  // namespace shake::protocol
