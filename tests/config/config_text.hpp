// Helpers for config tests: the shipped files as text, and single-line mutations of them.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shake::test {

inline std::string shipped_config_path(const std::string& name) {
  return std::string(SHAKE_SOURCE_DIR) + "/config/" + name;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// 1-based line of the first occurrence of `needle` in `text`.
inline int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  if (pos == std::string::npos) throw std::runtime_error("not found: " + needle);
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

/// `text` with the first `from` replaced by `to` (which must exist exactly once).
inline std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos || text.find(from, pos + 1) != std::string::npos) {
    throw std::runtime_error("expected exactly one occurrence of: " + from);
  }
  return text.replace(pos, from.size(), to);
}

}  // namespace shake::test
