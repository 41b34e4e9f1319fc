#include "control/reference/acceleration_units.hpp"

#include <array>
#include <cctype>
#include <utility>

namespace shake::control {
namespace {

/// Upper case without blanks, every spelling of "per second squared" made `/S2`.
std::string normalised(std::string_view units) {
  std::string u;
  for (const char c : units) {
    if (c != ' ' && c != '\t') u += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  for (const std::string_view form :
       {"/SEC/SEC", "/SEC**2", "/SEC^2", "/SEC2", "/S/S", "/S**2", "/S^2", "/SS"}) {
    const std::size_t at = u.find(form);
    if (at != std::string::npos && at + form.size() == u.size()) {
      u.replace(at, form.size(), "/S2");
      break;
    }
  }
  return u;
}

}  // namespace

std::optional<double> g_per_unit(std::string_view units) {
  static constexpr std::array<std::pair<std::string_view, double>, 8> kUnits{{
      {"G", 1.0},
      {"M/S2", 1.0 / kStandardGravityMps2},
      {"CM/S2", 0.01 / kStandardGravityMps2},
      {"GAL", 0.01 / kStandardGravityMps2},
      {"MM/S2", 0.001 / kStandardGravityMps2},
      {"IN/S2", 0.0254 / kStandardGravityMps2},
      {"FT/S2", 0.3048 / kStandardGravityMps2},
      {"G'S", 1.0},
  }};
  const std::string u = normalised(units);
  for (const auto& [name, factor] : kUnits) {
    if (u == name) return factor;
  }
  return std::nullopt;
}

std::string acceleration_units_list() {
  return "g, m/s^2, cm/s^2 (gal), mm/s^2, in/s^2, ft/s^2";
}

}  // namespace shake::control
