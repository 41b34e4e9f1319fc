// The iteration state in HDF5 (schema shaketable.state.v1), as the campaign folder keeps it
// (state.h5): readable from MATLAB (h5read, h5readatt) and Python (h5py) like the run files,
// with HDF5's own shuffle, deflate and Fletcher-32 checksum filters on every dataset.
//
// Root attributes: `schema`, `version` (kStateFileVersion), `method` (traditional | adaptive |
// secant), `next_kind` (0 control, 1 learning), `has_response` (0 | 1), `iteration`,
// `learning_runs`, `control_runs`, `channels`, `lines`, `band_lines` (secant). Datasets, in
// C order (h5py's shape): complex spectra `reference`, `noise_floor` (when measured),
// `drive`, `response`, `planned`, `model_input` and `model_planned` (secant) as lines x
// channels; `impedance` lines x n x n, `band_uu` and `band_yu` (secant) bands x n x n, each
// line's matrix stored column by column (h5py: J[l].T is J_l); `line_fit` (secant) lines x 7;
// `alpha` lines (complex); `active`, `frozen`, `gain_source`, `broyden` lines (uint8).
// Complex numbers are the compound {r, i} of two 64-bit floats (h5py reads them as complex128;
// MATLAB as a struct with fields r and i).
//
// Reading checks, before anything is allocated, that the root's counts are in range and the
// state they describe is within kMaxStateFileBytes, then that every dataset has the shape the
// counts give; a corrupt chunk fails its checksum. Every error names the file and the key.
#pragma once

#include <string>

#include "control/iterate/iteration_state.hpp"

namespace shake::control {
class FileSeal;
}

namespace shake::control::iterate {

/// The bytes of `state` as an HDF5 state file, the first `reserve` bytes left for the seal.
std::string state_hdf5_image(const IterationState& state, const std::string& path, bool sealed,
                             std::size_t reserve);

/// The state of an HDF5 state file held in `path` (read, its seal checked when given).
IterationState read_state_hdf5(const std::string& path, const FileSeal* seal);

/// True when `bytes` (a file's first bytes) start like an HDF5 file, sealed or not.
bool looks_like_hdf5(std::string_view bytes);

}  // namespace shake::control::iterate
