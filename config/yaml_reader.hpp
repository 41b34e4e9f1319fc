// Reading a YAML mapping key by key, with the key path, line and column of every problem.
//
// A MapReader wraps one mapping. Each accessor both reads a key and declares it known; finish()
// then reports the keys nobody asked for, with a "did you mean" for near misses. Errors are
// collected, not thrown, so one pass reports every problem of a file.
//
// With a KeySchema on the context (config/key_schema.hpp), every accessor also records the key
// it reads: its path, kind, range, need and the value `out` holds before the read (its
// default). That is how docs/configuration.md's reference tables are made from this code.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "config/diagnostic.hpp"

namespace shake::config {

class KeySchema;

class YamlContext {
 public:
  explicit YamlContext(std::string file) : file_(std::move(file)) {}
  void error(const YAML::Mark& mark, const std::string& key, std::string message);
  void error(const std::string& key, std::string message);  ///< not tied to one place
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  [[nodiscard]] bool failed() const { return !diagnostics_.empty(); }
  /// Records every key read from now on into `schema` (nullptr: none, the default). Reading
  /// does the same either way.
  void record_keys(KeySchema* schema) { schema_ = schema; }
  [[nodiscard]] KeySchema* schema() const { return schema_; }

 private:
  std::string file_;
  std::vector<Diagnostic> diagnostics_;
  KeySchema* schema_ = nullptr;
};

/// Numeric range; open ends exclude the bound.
struct Bounds {
  double lo;
  double hi;
  bool lo_open = false;
  bool hi_open = false;
  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] std::string describe() const;
};
Bounds positive(double hi = 1e300);      ///< (0, hi]
Bounds non_negative(double hi = 1e300);  ///< [0, hi]
Bounds any_finite();
Bounds in(double lo, double hi);  ///< [lo, hi]

enum class Need : std::uint8_t { Required, Optional };

/// What a key holds, as the reference tables name it.
enum class KeyKind : std::uint8_t {
  Number,
  Integer,
  Boolean,
  String,
  Strings,  ///< a list of strings
  Triple,   ///< [x, y, z]
  Pair,     ///< [a, b]
  Choice,   ///< one of a fixed set of words
  Section,  ///< a mapping of keys
  Sections  ///< a list of mappings
};

class MapReader {
 public:
  /// `node` must be a mapping; if it is not, that is reported and every read fails quietly.
  MapReader(YamlContext& ctx, YAML::Node node, std::string path);

  [[nodiscard]] bool valid() const { return valid_; }
  [[nodiscard]] bool has(const char* key);
  [[nodiscard]] std::string path_of(const std::string& key) const;
  [[nodiscard]] const YAML::Node& node() const { return node_; }
  [[nodiscard]] YamlContext& context() const { return ctx_; }

  /// The value node of `key` (declared known); a missing required key is reported.
  YAML::Node child(const char* key, Need need);
  /// child() of a mapping (`section`) or a list of mappings (`list`), recorded as such.
  YAML::Node section(const char* key, Need need);
  YAML::Node list(const char* key, Need need);

  /// Says, for the key schema, when the next key read is required: `need` there depends on
  /// other keys (e.g. "`kind` is `comedi`"). Nothing else; a no-op unless keys are recorded.
  MapReader& when(const char* condition) {
    if (recording()) condition_ = condition;
    return *this;
  }

  // Each returns true when the key was present and valid (then `out` is written).
  bool number(const char* key, double& out, const Bounds& bounds, Need need = Need::Required);
  bool integer(const char* key, int& out, long long lo, long long hi, Need need = Need::Required);
  bool unsigned64(const char* key, std::uint64_t& out, Need need = Need::Required);
  bool boolean(const char* key, bool& out, Need need = Need::Required);
  bool string(const char* key, std::string& out, Need need = Need::Required);
  bool strings(const char* key, std::vector<std::string>& out, Need need = Need::Required);
  bool vec3(const char* key, std::array<double, 3>& out, const Bounds& bounds,
            Need need = Need::Required);
  bool pair(const char* key, std::array<double, 2>& out, const Bounds& bounds,
            Need need = Need::Required);

  template <class E>
  bool choice(const char* key, E& out, std::initializer_list<std::pair<const char*, E>> options,
              Need need = Need::Required) {
    if (recording()) {
      std::vector<std::string> choices;
      std::string current;
      for (const auto& [name, value] : options) {
        choices.emplace_back(name);
        if (current.empty() && value == out) current = name;
      }
      record(key, KeyKind::Choice, need, "", current, std::move(choices));
    }
    std::string text;
    if (!read_string(key, text, need)) return false;
    std::vector<std::string> names;
    for (const auto& [name, value] : options) {
      if (text == name) {
        out = value;
        return true;
      }
      names.emplace_back(name);
    }
    report_bad_choice(key, text, names);
    return false;
  }

  /// Reports keys that no accessor declared. Call once, after all reads.
  void finish();

 private:
  [[nodiscard]] bool recording() const { return ctx_.schema() != nullptr; }
  /// Adds `key` to the context's schema (only call when recording()).
  void record(const char* key, KeyKind kind, Need need, std::string range,
              std::string default_value, std::vector<std::string> choices = {});
  bool read_string(const char* key, std::string& out, Need need);
  void report_bad_choice(const char* key, const std::string& text,
                         const std::vector<std::string>& names);
  bool scalar_number(const char* key, const YAML::Node& value, double& out, const Bounds& bounds);
  bool fixed_list(const char* key, double* out, std::size_t n, const Bounds& bounds, Need need);

  YamlContext& ctx_;
  YAML::Node node_;
  std::string path_;
  bool valid_ = false;
  std::vector<std::string> known_;
  const char* condition_ = nullptr;  ///< of the next key recorded (when())
};

/// Node kind in words, for "expected a mapping, got a sequence".
const char* node_kind(const YAML::Node& node);

/// Reports every key that a mapping anywhere under `root` has twice, at the second one and
/// naming the line of the first. yaml-cpp keeps the first and silently drops the others, so a
/// tighter `limits:` block appended to a rig file would be ignored. Aliased nodes are visited
/// once (no blow-up on alias bombs).
void report_duplicate_keys(YamlContext& ctx, const YAML::Node& root);

}  // namespace shake::config
