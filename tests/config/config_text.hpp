// Helpers for config tests: the shipped files as text, single-line mutations of them, and the
// check of a refused file's diagnostics.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/diagnostic.hpp"
#include "config/load.hpp"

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

/// The name refused texts are parsed under, as their diagnostics give it.
inline const std::string kRigFileName = "rig.yaml";

/// Parses `text` as kRigFileName expecting it refused; returns the diagnostics.
inline std::vector<config::Diagnostic> errors_of(const std::string& text) {
  const auto r = config::parse_rig_config(text, kRigFileName);
  EXPECT_FALSE(r.ok()) << "expected the configuration to be rejected";
  return r.errors;
}

/// The one diagnostic for `key`, checked for file, line and message fragment.
inline void expect_error(const std::vector<config::Diagnostic>& errors, const std::string& key,
                         int line, const std::string& fragment) {
  for (const auto& e : errors) {
    if (e.key != key) continue;
    EXPECT_EQ(e.file, kRigFileName);
    EXPECT_EQ(e.line, line) << e.str();
    EXPECT_NE(e.message.find(fragment), std::string::npos) << e.str();
    return;
  }
  ADD_FAILURE() << "no error for key '" << key << "'; got:\n" << config::join(errors);
}

}  // namespace shake::test
