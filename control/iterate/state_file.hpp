// Writing an iteration campaign's state to disk and reading it back (daemon restarts).
//
// Format (version 1), native little-endian: "SHKITER\0", u32 version, u32 byte-order mark
// 0x01020304, the header (method, next run kind, counters, channels, lines), the spectra,
// impedance and per-line arrays of IterationState in declaration order, and a trailing FNV-1a
// 64-bit checksum of everything before it. Writes are atomic: a temporary file in the same
// directory is written, fsync'ed and renamed over the target, so a crash leaves either the old
// or the new state, never a torn one.
#pragma once

#include <string>

#include "control/iterate/iteration_state.hpp"

namespace shake::control::iterate {

inline constexpr unsigned kStateFileVersion = 1;

/// Throws std::system_error naming the path when the file cannot be written.
void save_state(const IterationState& state, const std::string& path);

/// Throws config::InputError naming the file and the field for a missing, truncated, corrupt,
/// foreign or newer-version file.
IterationState load_state(const std::string& path);

}  // namespace shake::control::iterate
