// Does an FRF (from this test, a previous one, or another specimen) fit the rig?
//
// Channels (outputs and inputs, names and order) and the sampling rate must match the rig;
// the FRF's grid must cover the iteration band, and on every line of that band H must be
// invertible as the iteration inverts it (no line of zeros, no direction the regularised
// inverse drops). The rig description is not compared: an FRF from another specimen on the
// same tables is a normal starting point.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/identify/frf.hpp"

namespace shake::control {

/// The lines of `band_hz` on which H is zero, not finite, or has a singular value below
/// rcond times its largest, described as "lines 3-9 (0.24-0.98 Hz), ..."; nullopt if none.
std::optional<std::string> degenerate_lines(const Frf& frf, std::array<double, 2> band_hz,
                                            double rcond);

/// Every mismatch, one readable sentence each; empty when the FRF fits.
std::vector<std::string> check_frf_against_rig(const Frf& frf, const config::RigConfig& rig);

/// Throws std::runtime_error "<name>: FRF does not fit the rig: <every mismatch>" unless it fits.
void require_frf_fits_rig(const Frf& frf, const config::RigConfig& rig, const std::string& name);

}  // namespace shake::control
