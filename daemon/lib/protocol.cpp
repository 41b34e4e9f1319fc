#include "daemon/lib/protocol.hpp"

#include <algorithm>

#include "config/did_you_mean.hpp"

namespace shake::daemon {
namespace {

using FT = FieldType;

const char* type_name(FieldType t) {
  switch (t) {
    case FT::String:
      return "a string";
    case FT::Number:
      return "a number";
    case FT::Integer:
      return "an integer";
    case FT::Boolean:
      return "true or false";
    case FT::StringList:
      return "a list of strings";
    case FT::Object:
      return "an object";
  }
  return "?";
}

bool has_type(const json& v, FieldType t) {
  switch (t) {
    case FT::String:
      return v.is_string();
    case FT::Number:
      return v.is_number();
    case FT::Integer:
      return v.is_number_integer();
    case FT::Boolean:
      return v.is_boolean();
    case FT::StringList:
      return v.is_array() &&
             std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_string(); });
    case FT::Object:
      return v.is_object();
  }
  return false;
}

std::vector<std::string> command_names() {
  std::vector<std::string> names;
  for (const auto& c : command_specs()) names.emplace_back(c.name);
  return names;
}

std::optional<ProtocolError> check_fields(const json& request, const CommandSpec& spec) {
  std::vector<std::string> known = {"id", "cmd"};
  for (const auto& f : spec.fields) known.emplace_back(f.name);
  for (auto it = request.begin(); it != request.end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) != known.end()) continue;
    std::string message = "unknown field '" + it.key() + "' for '" + spec.name + "'";
    const std::string guess = config::closest_match(it.key(), known);
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    return ProtocolError{"unknown_field", message};
  }
  for (const auto& f : spec.fields) {
    const auto it = request.find(f.name);
    if (it == request.end() || it->is_null()) {
      if (f.required) {
        return ProtocolError{"missing_field", std::string("'") + spec.name + "' needs field '" +
                                                  f.name + "' (" + type_name(f.type) + ")"};
      }
      continue;
    }
    if (!has_type(*it, f.type)) {
      return ProtocolError{"bad_field", std::string("field '") + f.name + "' must be " +
                                            type_name(f.type) + ", got " + it->dump()};
    }
    if (!f.choices.empty() &&
        std::find(f.choices.begin(), f.choices.end(), it->get<std::string>()) == f.choices.end()) {
      std::string list;
      for (const auto& c : f.choices) list += (list.empty() ? "" : ", ") + c;
      return ProtocolError{"bad_field", std::string("field '") + f.name + "' must be one of " +
                                            list + ", got " + it->dump()};
    }
  }
  return std::nullopt;
}

}  // namespace

const std::vector<CommandSpec>& command_specs() {
  static const std::vector<CommandSpec> specs = {
      {"status", false, {}, "state, hydraulics, loop timing, current job"},
      {"subscribe", false, {}, "turn this connection into an event stream"},
      {"hydraulics",
       true,
       {{"state",
         FT::String,
         true,
         {"on", "off"},
         "on: low then high pressure; off: null, then off"}},
       "hydraulic power"},
      {"monitor",
       false,
       {{"signals", FT::StringList, true, {}, "signal names, e.g. T1_X1.displacement, X1.response"},
        {"rate_hz", FT::Number, false, {}, "decimated rate (default 50)"},
        {"duration_s", FT::Number, false, {}, "stop after this long (default: until disconnect)"}},
       "stream live signals"},
      {"set",
       true,
       {{"path", FT::String, true, {}, "e.g. servo.gains.x.kp, limits.valve_command"},
        {"value", FT::Number, true, {}, "new value (validated like the config file)"}},
       "change a servo gain or limit"},
      {"identify",
       true,
       {{"save_frf", FT::String, false, {}, "also write the FRF to this CSV file"}},
       "background-noise run + random excitation + H1 FRF"},
      {"play", true, {}, "play the current drive once"},
      {"iterate",
       true,
       {{"method", FT::String, false, {"adaptive", "traditional"}, "default from config"},
        {"iterations", FT::Integer, true, {}, "control iterations to run"},
        {"gain", FT::Number, false, {}, "traditional alpha"},
        {"learning_gain", FT::Number, false, {}, "adaptive learning gain"}},
       "iterate the drive of the loaded reference"},
      {"campaign",
       true,
       {{"reference", FT::String, false, {}, "reference file (AT2 or CSV); not with resume"},
        {"channel", FT::String, false, {}, "channel an AT2 reference drives"},
        {"frf", FT::String, false, {}, "FRF CSV file to use instead of identifying"},
        {"identify", FT::Boolean, false, {}, "identify the FRF on the rig first"},
        {"save_frf", FT::String, false, {}, "write the identified FRF here"},
        {"method", FT::String, false, {"adaptive", "traditional"}, "default from config"},
        {"iterations", FT::Integer, false, {}, "control iterations (required unless resume)"},
        {"gain", FT::Number, false, {}, "traditional alpha"},
        {"learning_gain", FT::Number, false, {}, "adaptive learning gain"},
        {"out", FT::String, true, {}, "campaign folder (absolute path written by the daemon)"},
        {"resume", FT::Boolean, false, {}, "continue the campaign in out from its last iteration"}},
       "reference -> FRF -> N iterations, into a campaign folder"},
      {"stop", true, {}, "finish the current run now with a ramp-down"},
      {"abort", true, {}, "immediate ramp of the valves to null"},
      {"reset", true, {}, "clear a latched fault"},
      {"save-frf", false, {{"path", FT::String, true, {}, "CSV file to write"}}, "save the FRF"},
      {"load-frf", true, {{"path", FT::String, true, {}, "CSV file to read"}}, "load an FRF"},
      {"load-reference",
       true,
       {{"path", FT::String, true, {}, "six-channel CSV, or an AT2 with channel"},
        {"channel", FT::String, false, {}, "channel an AT2 file drives"}},
       "load a reference"},
  };
  return specs;
}

const CommandSpec* find_command(std::string_view name) {
  for (const auto& c : command_specs()) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

ParsedRequest parse_request(std::string_view line) {
  ParsedRequest parsed;
  json request = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (request.is_discarded()) {
    parsed.result = ProtocolError{"malformed_json", "the line is not valid JSON"};
    return parsed;
  }
  if (!request.is_object()) {
    parsed.result = ProtocolError{"not_an_object", "a request must be a JSON object"};
    return parsed;
  }
  if (const auto id = request.find("id"); id != request.end()) parsed.id = *id;
  const auto cmd = request.find("cmd");
  if (cmd == request.end() || !cmd->is_string()) {
    parsed.result = ProtocolError{"missing_field", "a request needs \"cmd\" (a string)"};
    return parsed;
  }
  const std::string name = cmd->get<std::string>();
  const CommandSpec* spec = find_command(name);
  if (spec == nullptr) {
    std::string message = "unknown command '" + name + "'";
    const std::string guess = config::closest_match(name, command_names());
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    parsed.result = ProtocolError{"unknown_command", message};
    return parsed;
  }
  if (auto error = check_fields(request, *spec)) {
    parsed.result = *error;
    return parsed;
  }
  parsed.result = Request{parsed.id, name, std::move(request), spec};
  return parsed;
}

std::string reply_ok(const json& id, json body) {
  json reply = std::move(body);
  if (!reply.is_object()) reply = json{{"result", reply}};
  reply["id"] = id;
  reply["ok"] = true;
  return reply.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string reply_error(const json& id, const std::string& code, const std::string& message) {
  const json reply = {{"id", id}, {"ok", false}, {"error", {{"code", code}, {"message", message}}}};
  return reply.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string event_line(const std::string& kind, json body) {
  json line = std::move(body);
  line["event"] = kind;
  return line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace shake::daemon
