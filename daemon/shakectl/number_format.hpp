// How shakectl prints a number for a person: a fixed count of significant digits (an
// acceleration in g with 3: 0.503 g, 0.0100 g, 0.00123 g; never 0.0012 for 0.00123), and a
// reply's values with no more digits than they carry (not JSON's 17: 0.30000000000000004).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

namespace shake::daemon::shakectl {

/// `v` with `digits` significant digits, trailing zeros kept ("0.0100", "12.0", "100").
inline std::string significant(double v, int digits = 3) {
  char text[48];
  std::snprintf(text, sizeof text, "%#.*g", digits, v);
  std::string out = text;
  if (!out.empty() && out.back() == '.') out.pop_back();
  return out;
}

/// A reply's value for a person: a non-integer number with 6 significant digits (trailing
/// zeros dropped), a string bare, anything else as JSON.
inline std::string human(const nlohmann::json& v) {
  if (v.is_number_float()) {
    char text[48];
    std::snprintf(text, sizeof text, "%.6g", v.get<double>());
    return text;
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

}  // namespace shake::daemon::shakectl
