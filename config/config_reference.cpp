#include "config/config_reference.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "config/load.hpp"

namespace shake::config {

const char* key_kind_name(KeyKind kind) {
  switch (kind) {
    case KeyKind::Number:
      return "number";
    case KeyKind::Integer:
      return "integer";
    case KeyKind::Boolean:
      return "boolean";
    case KeyKind::String:
      return "string";
    case KeyKind::Strings:
      return "list of strings";
    case KeyKind::Triple:
      return "[x, y, z]";
    case KeyKind::Pair:
      return "[a, b]";
    case KeyKind::Choice:
      return "one of";
    case KeyKind::Section:
      return "section";
    case KeyKind::Sections:
      return "list of sections";
  }
  return "?";
}

std::vector<RigText> reference_rigs() {
  std::vector<RigText> rigs = shipped_rig_texts();
  const auto sim =
      std::find_if(rigs.begin(), rigs.end(), [](const RigText& r) { return r.name == "sim.yaml"; });
  if (sim == rigs.end()) throw std::logic_error("the shipped rigs have no sim.yaml");
  YAML::Node top = YAML::Load(sim->text);
  if (!top["backend"] || !top["backend"]["sim"]) {
    throw std::logic_error("sim.yaml has no backend.sim: where would the reference's fault go?");
  }
  // The example of sim.yaml's comment: what a fault's keys are is read from it.
  top["backend"]["sim"]["faults"] = YAML::Load(
      "[{time_s: 5, kind: sensor_dropout, actuator: T1_X1, sensor: displacement, mode: nan}]");
  // No shipped rig's simulator differs from its file: an empty plant_scale reads its keys.
  top["backend"]["sim"]["plant_scale"] = YAML::Node(YAML::NodeType::Map);
  // No shipped rig bounds `set` itself: an empty gain_max reads its keys, each left derived.
  if (!top["servo"]) throw std::logic_error("sim.yaml has no servo section");
  if (!top["servo"]["gain_max"]) top["servo"]["gain_max"] = YAML::Node(YAML::NodeType::Map);
  YAML::Emitter out;
  out << top;
  sim->text = out.c_str();
  return rigs;
}

namespace {

/// One reading of a key by one rig.
struct Reading {
  std::size_t rig;
  Need need;
  std::string condition;
  std::string default_value;
  bool derived;  ///< the default changes with the rest of the rig
};

/// `node` with every number scaled by `factor` (0 becoming 0.01 factor, an integer moving by at
/// least 1). What then falls out of its range is refused and keeps its value: no matter, only
/// the defaults the readers start from are compared.
YAML::Node perturbed(const YAML::Node& node, double factor) {
  if (node.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (auto it = node.begin(); it != node.end(); ++it) {
      out[it->first] = perturbed(it->second, factor);
    }
    return out;
  }
  if (node.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& item : node) out.push_back(perturbed(item, factor));
    return out;
  }
  long long i = 0;
  double d = 0;
  if (node.IsScalar() && YAML::convert<long long>::decode(node, i)) {
    const auto scaled = static_cast<long long>(std::llround(static_cast<double>(i) * factor));
    return YAML::Node(scaled != i ? scaled : factor > 1 ? i + 1 : i - 1);
  }
  if (node.IsScalar() && YAML::convert<double>::decode(node, d)) {
    return YAML::Node(format_number(d == 0 ? 0.01 * factor : factor * d));
  }
  return node;
}

/// The keys `rig` reads, each marked derived when a rig whose every number is larger or smaller
/// (perturbed()) starts that key from another value.
std::vector<std::pair<KeyRecord, bool>> read_keys(const RigText& rig) {
  KeySchema schema;
  const LoadResult loaded = parse_rig_config(rig.text, rig.name, &schema);
  if (!loaded.ok()) throw InputError(loaded.errors);
  std::vector<std::pair<KeyRecord, bool>> keys;
  for (const KeyRecord& k : schema.keys()) keys.emplace_back(k, false);
  for (const double factor : {1.5, 0.6}) {
    KeySchema other;
    YAML::Emitter text;
    text << perturbed(YAML::Load(rig.text), factor);
    (void)parse_rig_config(text.c_str(), rig.name, &other);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (i >= other.keys().size() || other.keys()[i].path != keys[i].first.path) {
        throw std::logic_error(rig.name + ": " + keys[i].first.path +
                               " is not read alike when the rig's numbers change");
      }
      keys[i].second =
          keys[i].second || other.keys()[i].default_value != keys[i].first.default_value;
    }
  }
  return keys;
}

struct MergedKey {
  KeyRecord first;
  std::vector<Reading> readings;
};

std::string rig_list(const std::vector<RigText>& rigs, const std::vector<std::size_t>& which) {
  std::string s;
  for (const std::size_t r : which) s += (s.empty() ? "" : ", ") + rigs[r].name;
  return s;
}

std::string required_text(const MergedKey& k, const std::vector<RigText>& rigs) {
  std::string condition;
  for (const auto& r : k.readings) {
    if (r.condition.empty()) continue;
    if (!condition.empty() && condition != r.condition) {
      throw std::logic_error(k.first.path + ": read with two conditions ('" + condition + "', '" +
                             r.condition + "')");
    }
    condition = r.condition;
  }
  if (!condition.empty()) return "if " + condition;
  std::vector<std::size_t> required, optional;
  for (const auto& r : k.readings) {
    auto& list = r.need == Need::Required ? required : optional;
    if (std::find(list.begin(), list.end(), r.rig) == list.end()) list.push_back(r.rig);
  }
  if (optional.empty()) return "yes";
  if (required.empty()) return "no";
  for (const std::size_t r : required) {
    if (std::find(optional.begin(), optional.end(), r) != optional.end()) {
      return "depends on the item";
    }
  }
  return "yes in " + rig_list(rigs, required) + "; no in " + rig_list(rigs, optional);
}

std::string value_text(KeyKind kind, const std::string& v) {
  switch (kind) {
    case KeyKind::String:
    case KeyKind::Choice:
      return v.empty() ? "none" : "`" + v + "`";
    case KeyKind::Strings:
      return v == "[]" ? "none" : "`" + v + "`";
    case KeyKind::Boolean:
      return "`" + v + "`";
    default:
      return v;
  }
}

std::string default_text(const MergedKey& k, const std::vector<RigText>& rigs) {
  if (k.first.kind == KeyKind::Section || k.first.kind == KeyKind::Sections) return "";
  // Each distinct default, with the rigs whose readings have it, in order of appearance.
  std::vector<std::pair<std::string, std::vector<std::size_t>>> values;
  std::map<std::size_t, int> values_of_rig;
  for (const auto& r : k.readings) {
    if (r.need != Need::Optional) continue;
    auto v = std::find_if(values.begin(), values.end(),
                          [&](const auto& e) { return e.first == r.default_value; });
    if (v == values.end()) v = values.insert(values.end(), {r.default_value, {}});
    if (std::find(v->second.begin(), v->second.end(), r.rig) == v->second.end()) {
      v->second.push_back(r.rig);
      ++values_of_rig[r.rig];
    }
  }
  if (values.empty()) return "";
  const bool derived =
      std::any_of(k.readings.begin(), k.readings.end(), [](const Reading& r) { return r.derived; });
  if (values.size() == 1 && !derived) return value_text(k.first.kind, values[0].first);
  const bool per_item = std::any_of(values_of_rig.begin(), values_of_rig.end(),
                                    [](const auto& e) { return e.second > 1; });
  if (per_item && !derived) {
    std::string s;
    for (const auto& e : values) s += (s.empty() ? "" : ", ") + value_text(k.first.kind, e.first);
    return "depends on the item: " + s;
  }
  // Each value with the rigs that start from it; one for all of them: "in each".
  std::string s;
  for (const auto& [v, which] : values) {
    s += (s.empty() ? "" : "; ") + value_text(k.first.kind, v) + " in ";
    s += values.size() == 1 && which.size() == rigs.size() && rigs.size() > 1
             ? "each shipped rig"
             : rig_list(rigs, which);
  }
  return "derived from the rig: " + s;
}

std::string range_text(const KeyRecord& k) {
  switch (k.kind) {
    case KeyKind::Triple:
    case KeyKind::Pair:
    case KeyKind::Strings:
      return "each " + k.range;
    case KeyKind::Choice: {
      std::string s;
      for (const auto& c : k.choices) s += (s.empty() ? "`" : ", `") + c + "`";
      return s;
    }
    default:
      return k.range;
  }
}

std::string top_section(const std::string& path) {
  return path.substr(0, path.find_first_of(".["));
}

std::string cell(const std::string& text) {
  std::string s;
  for (const char c : text) {
    if (c == '|') s += '\\';
    s += c;
  }
  return s;
}

}  // namespace

std::vector<ReferenceKey> reference_keys(const std::vector<RigText>& rigs) {
  std::vector<std::string> order;
  std::map<std::string, MergedKey> merged;
  for (std::size_t r = 0; r < rigs.size(); ++r) {
    std::string previous;  // the path this rig read last
    for (const auto& [key, derived] : read_keys(rigs[r])) {
      auto it = merged.find(key.path);
      if (it == merged.end()) {
        // After what this rig read before it: the reading order of every rig that has it.
        auto at =
            previous.empty() ? order.begin() : std::find(order.begin(), order.end(), previous) + 1;
        if (r == 0) at = order.end();
        order.insert(at, key.path);
        it = merged.emplace(key.path, MergedKey{key, {}}).first;
      } else if (it->second.first.kind != key.kind || it->second.first.range != key.range ||
                 it->second.first.choices != key.choices) {
        throw std::logic_error(key.path + ": read as two kinds of key (" + rigs[r].name + ")");
      }
      it->second.readings.push_back({r, key.need, key.condition, key.default_value, derived});
      previous = key.path;
    }
  }
  std::vector<ReferenceKey> keys;
  for (const auto& path : order) {
    const MergedKey& k = merged.at(path);
    keys.push_back(
        {path, k.first.kind, range_text(k.first), required_text(k, rigs), default_text(k, rigs)});
  }
  return keys;
}

std::string reference_markdown(const std::vector<ReferenceKey>& keys) {
  std::string out;
  std::string section;
  for (const auto& k : keys) {
    const std::string top = top_section(k.path);
    if (top != section) {
      if (!section.empty()) out += "\n";
      section = top;
      out += "### `" + section + "`\n\n";
      out += "| key | type | range or choices | required | default |\n";
      out += "|---|---|---|---|---|\n";
    }
    out += "| `" + cell(k.path) + "` | " + cell(key_kind_name(k.kind)) + " | " + cell(k.range) +
           " | " + cell(k.required) + " | " + cell(k.default_text) + " |\n";
  }
  return out.empty() ? out : out + "\n";
}

std::string config_reference_markdown() {
  const std::vector<ReferenceKey> keys = reference_keys(reference_rigs());
  // A section no rig has would be a row without the rows of its keys: say where to add it.
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].kind != KeyKind::Section && keys[i].kind != KeyKind::Sections) continue;
    const std::string& path = keys[i].path;
    const bool has_keys = i + 1 < keys.size() && (keys[i + 1].path.starts_with(path + ".") ||
                                                  keys[i + 1].path.starts_with(path + "[]."));
    if (!has_keys) {
      throw std::logic_error(path +
                             ": no rig of the reference has it, so its keys are unknown; "
                             "give it in reference_rigs() (config/config_reference.cpp)");
    }
  }
  return reference_markdown(keys);
}

}  // namespace shake::config
