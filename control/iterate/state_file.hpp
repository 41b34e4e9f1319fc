// Writing an iteration campaign's state to disk and reading it back (daemon restarts).
//
// The state is written in HDF5 (state_hdf5.hpp: schema shaketable.state.v1, HDF5's shuffle,
// deflate and checksum filters, sealed as the run files are when a seal is given), which
// MATLAB and h5py read. The binary layouts below are those of earlier campaign folders
// (state.bin): load_state still reads them, and save_state writes them on request (Packed,
// Raw) for the tests of that reader.
//
// Binary format (version 2), native little-endian: "SHKITER\0", u32 version, u32 byte-order mark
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

namespace shake::control {
class FileSeal;
}

namespace shake::control::iterate {

/// 2: the secant method; 3: its per-line fits; 4: their prior (reads 1 to 3 too: a version 2
/// secant state resumes with no per-line correction, a version 3 one with the FRF as prior).
/// The HDF5 state carries the same number as its `version`.
inline constexpr unsigned kStateFileVersion = 4;

/// Largest state file read (8 channels on 2^20 lines, 1.3 GB, is beyond any campaign here;
/// 6 channels of a 60 s record at 1 kHz are ~25 MB).
inline constexpr std::size_t kMaxStateFileBytes = std::size_t{1} << 30;

enum class StateEncoding { Hdf5, Packed, Raw };

/// Throws std::system_error naming the path when the file cannot be written. An HDF5 state
/// is sealed with `seal` when given (control/io/file_seal.hpp).
void save_state(const IterationState& state, const std::string& path,
                StateEncoding encoding = StateEncoding::Hdf5, const FileSeal* seal = nullptr);

/// Throws config::InputError naming the file and the field for a missing, truncated, corrupt,
/// foreign or newer-version file, and an HDF5 state whose seal does not hold when `seal` is
/// given (a binary state of an earlier version has no seal: its own checksum is checked).
IterationState load_state(const std::string& path, const FileSeal* seal = nullptr);

/// Same from the bytes of a file; `name` stands for the file in messages.
IterationState parse_state(std::string_view bytes, const std::string& name);

}  // namespace shake::control::iterate
