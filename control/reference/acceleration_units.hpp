// Units of a recorded acceleration, as the record files write them, and their factor to g
// (standard gravity 9.80665 m/s^2). One list for every loader (AT2, RPC III), so that a file
// says `CM/SEC/SEC`, `gal` or `m/s^2` and means the same here whatever its format.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace shake::control {

inline constexpr double kStandardGravityMps2 = 9.80665;

/// g per unit of `units` (case and blanks ignored; `^2`, `**2`, `2`, `/S/S` and `/SEC/SEC`
/// alike): g, m/s^2, cm/s^2 (gal), mm/s^2, in/s^2, ft/s^2. Nullopt for anything else (a
/// length such as mm, a velocity, volts): not an acceleration.
std::optional<double> g_per_unit(std::string_view units);

/// The accepted spellings, for messages: "g, m/s^2, cm/s^2 (gal), mm/s^2, in/s^2, ft/s^2".
std::string acceleration_units_list();

}  // namespace shake::control
