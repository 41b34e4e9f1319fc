// Where a key path such as {"tables", 1, "actuators", 3, "name"} sits in the file, for messages.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>

namespace shake::config {

struct Step {
  const char* key = nullptr;
  int index = -1;
  Step(const char* k) : key(k) {}  // NOLINT(google-explicit-constructor)
  Step(int i) : index(i) {}        // NOLINT(google-explicit-constructor)
};

/// Mark of the deepest node of `path` that exists (the top if none does).
inline YAML::Mark mark_at(const YAML::Node& top, std::initializer_list<Step> path) {
  YAML::Node node = top;
  YAML::Mark mark = top.Mark();
  for (const Step& s : path) {
    const YAML::Node next = s.key ? node[s.key] : node[static_cast<std::size_t>(s.index)];
    if (!next.IsDefined()) break;
    node = next;
    mark = node.Mark();
  }
  return mark;
}

inline std::string indexed(const std::string& base, int i) {
  return base + "[" + std::to_string(i) + "]";
}

}  // namespace shake::config
