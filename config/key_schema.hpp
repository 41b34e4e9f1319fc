// The keys a rig file's readers read, as they read them: the schema that docs/configuration.md's
// reference tables are made from (config_reference.hpp).
//
// Set on a YamlContext (YamlContext::record_keys), a KeySchema receives one KeyRecord per
// accessor call of every MapReader on that context, in reading order, present or absent key
// alike. Recording only copies: what the readers write and report is the same with or without.
#pragma once

#include <string>
#include <vector>

#include "config/yaml_reader.hpp"

namespace shake::config {

struct KeyRecord {
  std::string path;  ///< the key's full path, list indices folded: `tables[].actuators[].name`
  KeyKind kind = KeyKind::Number;
  /// What a value must be: Bounds::describe() of a number (of each item of a list of numbers),
  /// "in [lo, hi]" of an integer, "non-empty" of a string; empty for the rest.
  std::string range;
  std::vector<std::string> choices;  ///< of a KeyKind::Choice, in the reader's order
  Need need = Need::Required;
  /// When `need` depends on other keys (MapReader::when()): in words; empty otherwise.
  std::string condition;
  /// What the key's variable held before the read, i.e. what an absent key leaves (empty for
  /// a section or a list of sections). Numbers as Bounds::describe() writes them.
  std::string default_value;
};

class KeySchema {
 public:
  void add(KeyRecord record) { keys_.push_back(std::move(record)); }
  [[nodiscard]] const std::vector<KeyRecord>& keys() const { return keys_; }

 private:
  std::vector<KeyRecord> keys_;
};

/// A number as the reference and Bounds::describe() write it (6 significant digits).
std::string format_number(double v);

/// `path` with every list index folded: `tables[1].actuators[3]` -> `tables[].actuators[]`.
std::string fold_indices(const std::string& path);

}  // namespace shake::config
