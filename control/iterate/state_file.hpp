// Writing an iteration campaign's state to disk and reading it back (daemon restarts).
//
// Format (version 2), native little-endian: "SHKITER\0", u32 version, u32 byte-order mark
// 0x01020304, the header (method, next run kind, counters, channels, lines), the spectra,
// impedance and per-line arrays of IterationState in declaration order, for the secant method
// then i32 band_lines, U, planned U and the bands' two sums, and a trailing FNV-1a
// 64-bit checksum of everything before it. The sizes the header announces must add up to the
// file's size before anything is allocated. Writes are atomic (control/io/atomic_write.hpp):
// a crash leaves either the old or the new state, never a torn one, and a temporary left by a
// killed process is removed by the next save or load of the same file. Version 1 (no secant
// method, otherwise the same) is read too.
//
// Packed (the default): "SHKITER\0", u32 0x10000 | the version of the image inside, u32
// byte-order mark, u64 size of the image, then the image (the format above, checksum and
// all) with its bytes shuffled by 8 and deflated (control/io/shuffle_deflate.hpp): a
// campaign's state is a fifth of its raw size (11.9 MB -> 2.6 MB for a 22 s adaptive one).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "control/iterate/iteration_state.hpp"

namespace shake::control::iterate {

/// 2: the secant method; 3: its per-line fits; 4: their prior (reads 1 to 3 too: a version 2
/// secant state resumes with no per-line correction, a version 3 one with the FRF as prior).
inline constexpr unsigned kStateFileVersion = 4;

/// Largest state file read (8 channels on 2^20 lines, 1.3 GB, is beyond any campaign here;
/// 6 channels of a 60 s record at 1 kHz are ~25 MB).
inline constexpr std::size_t kMaxStateFileBytes = std::size_t{1} << 30;

enum class StateEncoding { Packed, Raw };

/// Throws std::system_error naming the path when the file cannot be written.
void save_state(const IterationState& state, const std::string& path,
                StateEncoding encoding = StateEncoding::Packed);

/// Throws config::InputError naming the file and the field for a missing, truncated, corrupt,
/// foreign or newer-version file.
IterationState load_state(const std::string& path);

/// Same from the bytes of a file; `name` stands for the file in messages.
IterationState parse_state(std::string_view bytes, const std::string& name);

}  // namespace shake::control::iterate
