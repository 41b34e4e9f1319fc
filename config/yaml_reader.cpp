#include "config/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "config/did_you_mean.hpp"
#include "config/key_schema.hpp"

namespace shake::config {

void YamlContext::error(const YAML::Mark& mark, const std::string& key, std::string message) {
  // yaml-cpp marks are zero-based; an invalid mark is reported without a position.
  const bool known = mark.line >= 0 && mark.pos >= 0;
  diagnostics_.push_back(
      {file_, known ? mark.line + 1 : 0, known ? mark.column + 1 : 0, key, std::move(message)});
}

void YamlContext::error(const std::string& key, std::string message) {
  diagnostics_.push_back({file_, 0, 0, key, std::move(message)});
}

bool Bounds::contains(double v) const {
  if (!std::isfinite(v)) return false;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Bounds::describe() const {
  if (lo <= -1e300 && hi >= 1e300) return "finite";
  if (hi >= 1e300) return (lo_open ? "> " : ">= ") + format_number(lo);
  return "in " + std::string(1, lo_open ? '(' : '[') + format_number(lo) + ", " +
         format_number(hi) + (hi_open ? ')' : ']');
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string fold_indices(const std::string& path) {
  std::string out;
  out.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += path[i];
    if (path[i] != '[') continue;
    std::size_t j = i + 1;
    while (j < path.size() && path[j] >= '0' && path[j] <= '9') ++j;
    if (j > i + 1 && j < path.size() && path[j] == ']') i = j - 1;  // keep the ']'
  }
  return out;
}

Bounds positive(double hi) {
  return {0.0, hi, true, false};
}
Bounds non_negative(double hi) {
  return {0.0, hi};
}
Bounds any_finite() {
  return {-1e300, 1e300};
}
Bounds in(double lo, double hi) {
  return {lo, hi};
}

const char* node_kind(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Null:
      return "nothing (null)";
    default:
      return "an undefined value";
  }
}

MapReader::MapReader(YamlContext& ctx, YAML::Node node, std::string path)
    : ctx_(ctx), node_(std::move(node)), path_(std::move(path)) {
  valid_ = node_.IsMap();
  if (!valid_) {
    ctx_.error(node_.Mark(), path_.empty() ? std::string("(top level)") : path_,
               std::string("expected a mapping of keys, got ") + node_kind(node_));
  }
}

std::string MapReader::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool MapReader::has(const char* key) {
  known_.emplace_back(key);
  return valid_ && node_[key].IsDefined() && !node_[key].IsNull();
}

void MapReader::record(const char* key, KeyKind kind, Need need, std::string range,
                       std::string default_value, std::vector<std::string> choices) {
  KeyRecord r;
  r.path = fold_indices(path_of(key));
  r.kind = kind;
  r.range = std::move(range);
  r.choices = std::move(choices);
  r.need = need;
  if (condition_ != nullptr) r.condition = condition_;
  condition_ = nullptr;
  if (need == Need::Optional) r.default_value = std::move(default_value);
  ctx_.schema()->add(std::move(r));
}

YAML::Node MapReader::section(const char* key, Need need) {
  if (recording()) record(key, KeyKind::Section, need, "", "");
  return child(key, need);
}

YAML::Node MapReader::list(const char* key, Need need) {
  if (recording()) record(key, KeyKind::Sections, need, "", "");
  return child(key, need);
}

YAML::Node MapReader::child(const char* key, Need need) {
  known_.emplace_back(key);
  if (!valid_) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node value = node_[key];
  if ((!value.IsDefined() || value.IsNull()) && need == Need::Required) {
    ctx_.error(node_.Mark(), path_of(key), "missing required key");
  }
  return value;
}

bool MapReader::scalar_number(const char* key, const YAML::Node& value, double& out,
                              const Bounds& bounds) {
  double v = 0.0;
  if (!value.IsScalar() || !YAML::convert<double>::decode(value, v)) {
    ctx_.error(value.Mark(), key,
               std::string("expected a number, got ") +
                   (value.IsScalar() ? "'" + value.Scalar() + "'" : std::string(node_kind(value))));
    return false;
  }
  if (!bounds.contains(v)) {
    std::ostringstream s;
    s << "must be " << bounds.describe() << ", got " << value.Scalar();
    ctx_.error(value.Mark(), key, s.str());
    return false;
  }
  out = v;
  return true;
}

bool MapReader::number(const char* key, double& out, const Bounds& bounds, Need need) {
  if (recording()) record(key, KeyKind::Number, need, bounds.describe(), format_number(out));
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  return scalar_number(path_of(key).c_str(), value, out, bounds);
}

bool MapReader::integer(const char* key, int& out, long long lo, long long hi, Need need) {
  if (recording()) {
    record(key, KeyKind::Integer, need,
           "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", std::to_string(out));
  }
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  long long v = 0;
  if (!value.IsScalar() || !YAML::convert<long long>::decode(value, v)) {
    ctx_.error(value.Mark(), path_of(key),
               std::string("expected an integer, got ") +
                   (value.IsScalar() ? "'" + value.Scalar() + "'" : std::string(node_kind(value))));
    return false;
  }
  if (v < lo || v > hi) {
    ctx_.error(value.Mark(), path_of(key),
               "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                   value.Scalar());
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool MapReader::unsigned64(const char* key, std::uint64_t& out, Need need) {
  if (recording()) record(key, KeyKind::Integer, need, ">= 0", std::to_string(out));
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  unsigned long long v = 0;
  const bool negative = value.IsScalar() && !value.Scalar().empty() && value.Scalar()[0] == '-';
  if (!value.IsScalar() || negative || !YAML::convert<unsigned long long>::decode(value, v)) {
    ctx_.error(
        value.Mark(), path_of(key),
        "expected a non-negative integer, got '" + (value.IsScalar() ? value.Scalar() : "") + "'");
    return false;
  }
  out = v;
  return true;
}

bool MapReader::boolean(const char* key, bool& out, Need need) {
  if (recording()) record(key, KeyKind::Boolean, need, "", out ? "true" : "false");
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  bool v = false;
  if (!value.IsScalar() || !YAML::convert<bool>::decode(value, v)) {
    ctx_.error(value.Mark(), path_of(key),
               "expected true or false, got '" + (value.IsScalar() ? value.Scalar() : "") + "'");
    return false;
  }
  out = v;
  return true;
}

bool MapReader::string(const char* key, std::string& out, Need need) {
  if (recording()) record(key, KeyKind::String, need, "non-empty", out);
  return read_string(key, out, need);
}

bool MapReader::read_string(const char* key, std::string& out, Need need) {
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  if (!value.IsScalar() || value.Scalar().empty()) {
    ctx_.error(value.Mark(), path_of(key),
               std::string("expected a non-empty string, got ") + node_kind(value));
    return false;
  }
  out = value.Scalar();
  return true;
}

bool MapReader::strings(const char* key, std::vector<std::string>& out, Need need) {
  if (recording()) {
    std::string items;
    for (const auto& item : out) items += (items.empty() ? "" : ", ") + item;
    record(key, KeyKind::Strings, need, "non-empty", "[" + items + "]");
  }
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  if (!value.IsSequence()) {
    ctx_.error(value.Mark(), path_of(key),
               std::string("expected a list of strings, got ") + node_kind(value));
    return false;
  }
  std::vector<std::string> items;
  bool ok = true;
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (!value[i].IsScalar() || value[i].Scalar().empty()) {
      ctx_.error(value[i].Mark(), path_of(key) + "[" + std::to_string(i) + "]",
                 "expected a non-empty string");
      ok = false;
    } else {
      items.push_back(value[i].Scalar());
    }
  }
  if (ok) out = std::move(items);
  return ok;
}

bool MapReader::fixed_list(const char* key, double* out, std::size_t n, const Bounds& bounds,
                           Need need) {
  const YAML::Node value = child(key, need);
  if (!value.IsDefined() || value.IsNull()) return false;
  if (!value.IsSequence() || value.size() != n) {
    ctx_.error(value.Mark(), path_of(key),
               "expected a list of " + std::to_string(n) + " numbers, got " +
                   (value.IsSequence() ? std::to_string(value.size()) + " items"
                                       : std::string(node_kind(value))));
    return false;
  }
  bool ok = true;
  std::vector<double> tmp(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string item = path_of(key) + "[" + std::to_string(i) + "]";
    ok = scalar_number(item.c_str(), value[i], tmp[i], bounds) && ok;
  }
  if (ok) std::copy(tmp.begin(), tmp.end(), out);
  return ok;
}

namespace {
template <std::size_t N>
std::string number_list_text(const std::array<double, N>& values) {
  std::string s;
  for (const double v : values) s += (s.empty() ? "[" : ", ") + format_number(v);
  return s + "]";
}
}  // namespace

bool MapReader::vec3(const char* key, std::array<double, 3>& out, const Bounds& bounds, Need need) {
  if (recording()) record(key, KeyKind::Triple, need, bounds.describe(), number_list_text(out));
  return fixed_list(key, out.data(), 3, bounds, need);
}

bool MapReader::pair(const char* key, std::array<double, 2>& out, const Bounds& bounds, Need need) {
  if (recording()) record(key, KeyKind::Pair, need, bounds.describe(), number_list_text(out));
  return fixed_list(key, out.data(), 2, bounds, need);
}

void MapReader::report_bad_choice(const char* key, const std::string& text,
                                  const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  std::string message = "'" + text + "' is not one of: " + list;
  const std::string guess = closest_match(text, names);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  ctx_.error(node_[key].Mark(), path_of(key), message);
}

void MapReader::finish() {
  if (!valid_) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string message = "unknown key";
    const std::string guess = closest_match(key, known_);
    if (!guess.empty()) message += "; did you mean '" + guess + "'?";
    ctx_.error(it->first.Mark(), path_of(key), message);
  }
}

}  // namespace shake::config

namespace shake::config {
namespace {

struct DuplicateWalk {
  YamlContext& ctx;
  std::set<std::pair<int, int>> visited;  ///< (position in the text, node type) of each node

  void visit(const YAML::Node& node, const std::string& path) {
    if (!node.IsMap() && !node.IsSequence()) return;
    // An alias is the anchored node itself: a node at the same place was walked already.
    if (!visited.emplace(node.Mark().pos, static_cast<int>(node.Type())).second) return;
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i)
        visit(node[i], path + "[" + std::to_string(i) + "]");
      return;
    }
    std::vector<std::pair<std::string, YAML::Mark>> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      const std::string name = key.IsScalar() ? key.Scalar() : std::string();
      const std::string key_path = path.empty() ? name : path + "." + name;
      if (key.IsScalar()) {
        const auto first =
            std::find_if(seen.begin(), seen.end(), [&](const auto& s) { return s.first == name; });
        if (first != seen.end()) {
          ctx.error(key.Mark(), key_path,
                    "duplicate key: '" + name + "' is given at lines " +
                        std::to_string(first->second.line + 1) + " and " +
                        std::to_string(key.Mark().line + 1) +
                        " (only the first would count); give it once");
          continue;
        }
        seen.emplace_back(name, key.Mark());
      }
      visit(it->second, key_path);
    }
  }
};

}  // namespace

void report_duplicate_keys(YamlContext& ctx, const YAML::Node& root) {
  DuplicateWalk walk{ctx, {}};
  walk.visit(root, "");
}

}  // namespace shake::config
