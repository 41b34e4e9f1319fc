// FRF files: CSV with metadata comment lines, a header, one row per frequency line.
//
//     # shaketable FRF
//     # rig: two 6-DOF tables with a 13 t specimen (simulated)
//     # fs_hz: 1000
//     # segment: 4096
//     # band_hz: 0.1 20
//     # outputs: X1 Y1 Z1 X2 Y2 Z2
//     # inputs: X1 Y1 Z1 X2 Y2 Z2
//     f_hz,H_X1_X1_re,H_X1_X1_im,H_X1_Y1_re,...,H_Z2_Z2_im,coh_X1,...,coh_Z2
// Pairs run over outputs, then inputs. Metadata lines are optional: without them the
// channels come from the header (coh_<out> columns name the outputs), fs from the last line
// (taken as Nyquist) and the segment from the line count. Numbers round-trip exactly.
#pragma once

#include <string>

#include "control/identify/frf.hpp"

namespace shake::control {

/// Writes `frf` to `path`; throws config::InputError naming the file if it cannot be written.
void save_frf_csv(const std::string& path, const Frf& frf);

/// Reads an FRF; throws config::InputError naming the file, line and column on bad input.
Frf load_frf_csv(const std::string& path);

/// Same from text; `name` stands for the file in messages.
Frf parse_frf_csv(const std::string& text, const std::string& name);

}  // namespace shake::control
