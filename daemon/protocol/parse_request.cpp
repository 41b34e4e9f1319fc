#include "daemon/protocol/parse_request.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "config/did_you_mean.hpp"

namespace shake::protocol {
namespace {

Error error(ErrorCode code, std::string message) {
  return Error{code, std::move(message)};
}

bool has_type(const json& v, FieldType t) {
  switch (t) {
    case FieldType::String:
    case FieldType::Path:
      return v.is_string();
    case FieldType::Number:
      return v.is_number();
    case FieldType::Integer:
      return v.is_number_integer();
    case FieldType::Boolean:
      return v.is_boolean();
    case FieldType::StringList:
      return v.is_array() &&
             std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_string(); });
  }
  return false;
}

/// The value as a double for a range check; integers without narrowing them first.
double numeric(const json& v) {
  if (v.is_number_unsigned()) return static_cast<double>(v.get<std::uint64_t>());
  if (v.is_number_integer()) return static_cast<double>(v.get<std::int64_t>());
  return v.get<double>();
}

/// A parser callback that keeps the first key found twice in one object (nlohmann keeps the
/// last value silently).
json::parser_callback_t duplicate_key_finder(std::string& duplicate) {
  auto keys = std::make_shared<std::vector<std::vector<std::string>>>();
  return [keys, &duplicate](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys->emplace_back();
    if (event == json::parse_event_t::object_end && !keys->empty()) keys->pop_back();
    if (event == json::parse_event_t::key && !keys->empty()) {
      auto& seen = keys->back();
      const std::string k = parsed.get<std::string>();
      if (std::find(seen.begin(), seen.end(), k) != seen.end()) {
        if (duplicate.empty()) duplicate = k;
      } else {
        seen.push_back(k);
      }
    }
    return true;
  };
}

std::optional<Error> check_value(const CommandSpec& spec, const FieldSpec& f, const json& v) {
  const std::string where = std::string("field '") + f.name + "' of '" + spec.name + "'";
  if (!has_type(v, f.type)) {
    return error(ErrorCode::BadField,
                 where + " must be " + field_type_name(f.type) + ", got " + v.dump());
  }
  if ((f.type == FieldType::String || f.type == FieldType::Path) && v.get<std::string>().empty()) {
    return error(ErrorCode::BadValue, where + " must not be empty");
  }
  if (f.type == FieldType::Path) {
    // The daemon's working directory is not the client's: a relative path would name another
    // file than the operator meant (shakectl sends absolute ones).
    const std::string path = v.get<std::string>();
    if (path.find('\0') != std::string::npos) {
      return error(ErrorCode::BadValue, where + " must not contain a NUL character");
    }
    if (path.front() != '/') {
      return error(ErrorCode::BadValue,
                   where +
                       " must be an absolute path (the daemon's working directory is not "
                       "the client's), got " +
                       v.dump());
    }
  }
  if (!f.choices.empty()) {
    const std::string s = v.get<std::string>();
    const bool known = std::any_of(f.choices.begin(), f.choices.end(),
                                   [&](const Choice& c) { return s == c.value; });
    if (!known) {
      std::string list;
      for (const auto& c : f.choices) list += (list.empty() ? "" : ", ") + std::string(c.value);
      return error(ErrorCode::BadField, where + " must be one of " + list + ", got " + v.dump());
    }
  }
  if (f.type == FieldType::Number || f.type == FieldType::Integer) {
    const double x = numeric(v);
    if (!std::isfinite(x)) return error(ErrorCode::BadValue, where + " must be finite");
    if (f.range && !f.range->holds(x)) {
      return error(ErrorCode::BadValue,
                   where + " must be in " + f.range->describe() + ", got " + v.dump());
    }
    if (f.type == FieldType::Integer &&
        (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())) {
      return error(ErrorCode::BadValue, where + " is out of range: " + v.dump());
    }
  }
  return std::nullopt;
}

/// A field counts as given when it is there, not null and not false.
bool given(const json& request, const char* name) {
  const auto it = request.find(name);
  return it != request.end() && !it->is_null() && *it != json(false);
}

std::optional<Error> check_combinations(const json& request, const CommandSpec& spec) {
  for (const auto& f : spec.fields) {
    if (f.required_unless != nullptr && !given(request, f.name) &&
        !given(request, f.required_unless)) {
      return error(ErrorCode::MissingField, std::string("'") + spec.name + "' needs field '" +
                                                f.name + "' (or '" + f.required_unless + "')");
    }
    if (!given(request, f.name)) continue;
    for (const char* other : f.excludes) {
      if (given(request, other)) {
        return error(ErrorCode::BadField, std::string("'") + spec.name + "': give '" + f.name +
                                              "' or '" + other + "', not both");
      }
    }
  }
  return std::nullopt;
}

std::optional<Error> check_fields(const json& request, const CommandSpec& spec) {
  std::vector<std::string> known = {"id", "cmd"};
  for (const auto& f : spec.fields) known.emplace_back(f.name);
  for (auto it = request.begin(); it != request.end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) != known.end()) continue;
    std::string message = "unknown field '" + it.key() + "' for '" + spec.name + "'";
    const std::string guess = config::closest_match(it.key(), known);
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    return error(ErrorCode::UnknownField, message);
  }
  for (const auto& f : spec.fields) {
    const auto it = request.find(f.name);
    if (it == request.end() || it->is_null()) {
      if (f.required) {
        return error(ErrorCode::MissingField, std::string("'") + spec.name + "' needs field '" +
                                                  f.name + "' (" + field_type_name(f.type) + ")");
      }
      continue;
    }
    if (auto e = check_value(spec, f, *it)) return e;
  }
  return check_combinations(request, spec);
}

// ---- typed requests from validated JSON ---------------------------------------------------

std::optional<std::string> opt_string(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<std::string>();
}
std::optional<double> opt_number(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<double>();
}
std::optional<int> opt_int(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return static_cast<int>(it->get<std::int64_t>());  // range checked already
}
bool flag(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_boolean() && it->get<bool>();
}
std::optional<IterationMethod> opt_method(const json& j) {
  const auto name = opt_string(j, "method");
  return name ? method_from_name(*name) : std::nullopt;
}

Request build(Command c, const json& j) {
  switch (c) {
    case Command::Status:
      return StatusRequest{};
    case Command::Subscribe:
      return SubscribeRequest{};
    case Command::Monitor:
      return MonitorRequest{j.at("signals").get<std::vector<std::string>>(),
                            opt_number(j, "rate_hz"), opt_number(j, "duration_s")};
    case Command::Hydraulics:
      return HydraulicsRequest{j.at("state") == "on", j.at("state") == "low"};
    case Command::Set:
      return SetRequest{j.at("path").get<std::string>(), j.at("value").get<double>()};
    case Command::Identify:
      return IdentifyRequest{opt_string(j, "save_frf")};
    case Command::Play:
      return PlayRequest{};
    case Command::Iterate:
      return IterateRequest{*opt_int(j, "iterations"), opt_method(j), opt_number(j, "gain"),
                            opt_number(j, "learning_gain")};
    case Command::Campaign: {
      CampaignRequest r;
      r.reference = opt_string(j, "reference");
      r.channel = opt_string(j, "channel");
      r.frf = opt_string(j, "frf");
      r.identify = flag(j, "identify");
      r.save_frf = opt_string(j, "save_frf");
      r.method = opt_method(j);
      r.iterations = opt_int(j, "iterations");
      r.gain = opt_number(j, "gain");
      r.learning_gain = opt_number(j, "learning_gain");
      r.levels = opt_string(j, "levels");
      r.out = j.at("out").get<std::string>();
      r.resume = flag(j, "resume");
      return r;
    }
    case Command::Stop:
      return StopRequest{};
    case Command::Abort:
      return AbortRequest{};
    case Command::Reset:
      return ResetRequest{flag(j, "valve_checked")};
    case Command::SaveFrf:
      return SaveFrfRequest{j.at("path").get<std::string>()};
    case Command::LoadFrf:
      return LoadFrfRequest{j.at("path").get<std::string>()};
    case Command::LoadReference:
      return LoadReferenceRequest{j.at("path").get<std::string>(), opt_string(j, "channel")};
    case Command::Valve:
      return ValveRequest{j.at("actuator").get<std::string>(), j.at("offset").get<double>(),
                          opt_number(j, "seconds")};
    case Command::Friction:
      return FrictionRequest{};
  }
  return StatusRequest{};
}

}  // namespace

ParseResult parse_request(std::string_view line) {
  ParseResult parsed;
  std::string duplicate;
  json request = json::parse(line, duplicate_key_finder(duplicate), /*allow_exceptions=*/false);
  if (request.is_discarded()) {
    parsed.result = error(ErrorCode::MalformedJson, "the line is not valid JSON");
    return parsed;
  }
  if (!duplicate.empty()) {
    // {"cmd":"status","cmd":"hydraulics",...} would be the last one's: refused, as the config
    // loader refuses a key given twice.
    if (request.is_object() && request.contains("id")) parsed.id = request["id"];
    parsed.result = error(ErrorCode::BadField,
                          "field '" + duplicate + "' is given twice in the request; give it once");
    return parsed;
  }
  if (!request.is_object()) {
    parsed.result = error(ErrorCode::NotAnObject, "a request must be a JSON object");
    return parsed;
  }
  if (const auto id = request.find("id"); id != request.end()) {
    // An id comes back as it came: a number beyond 64 bits (or with a fraction) would come back
    // as a double, which a client matching replies by id does not recognise.
    if (id->is_number_float()) {
      parsed.result = error(ErrorCode::BadField,
                            "id " + id->dump() +
                                " would not come back as sent: give a string, or an integer of at "
                                "most 64 bits");
      return parsed;
    }
    parsed.id = *id;
  }
  const auto cmd = request.find("cmd");
  if (cmd == request.end() || !cmd->is_string()) {
    parsed.result = error(ErrorCode::MissingField, "a request needs \"cmd\" (a string)");
    return parsed;
  }
  const std::string name = cmd->get<std::string>();
  const CommandSpec* spec = find_command(name);
  if (spec == nullptr) {
    std::string message = "unknown command '" + name + "'";
    const std::string guess = config::closest_match(name, command_names());
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    parsed.result = error(ErrorCode::UnknownCommand, message);
    return parsed;
  }
  if (auto e = check_fields(request, *spec)) {
    parsed.result = *e;
    return parsed;
  }
  ParsedRequest r;
  r.id = parsed.id;
  r.spec = spec;
  r.request = build(spec->id, request);
  r.allowed = spec->allowed;
  r.needs = spec->needs;
  for (const auto& f : spec->fields) {
    const auto it = request.find(f.name);
    if (f.choices.empty() || it == request.end() || it->is_null()) continue;
    for (const auto& c : f.choices) {
      if (*it != c.value || c.allowed.empty()) continue;
      r.allowed = c.allowed;
      if (c.needs != nullptr) r.needs = c.needs;
    }
  }
  parsed.result = std::move(r);
  return parsed;
}

std::optional<Error> state_refusal(const ParsedRequest& r, DaemonState state) {
  if (r.allowed.contains(state)) return std::nullopt;
  std::string message = "'" + std::string(r.spec->name) + "' is not allowed in state " +
                        state_name(state) + " (only in " + r.allowed.describe() + ")";
  if (r.needs != nullptr && *r.needs != '\0') message += ": " + std::string(r.needs);
  return Error{ErrorCode::WrongState, message};
}

}  // namespace shake::protocol
