// PEER AT2 acceleration files, in every dialect of the strong-motion databases:
//
//   old PEER (2000):  line 4 `NPTS=  4000, DT= .01000 SEC`
//   NGA-West1 (2005): line 4 `4096    0.0100    NPTS, DT`
//   NGA-West2:        line 4 `NPTS=   5372, DT=   .0100 SEC,` padded to 80 columns, and a
//                     partial last data row
//   Pacific Engineering (PEA): every line ends CR CR LF, header lines space-padded
//
// Lines 1-3 are free text (line 3 names the units: `... IN UNITS OF G`); after the NPTS/DT
// line come NPTS numbers in any number per row (Fortran E format, e.g. `-.6028715E-02`).
// Units of g are kept; other accelerations (cm/s^2 as CM/S/S, CM/SEC/SEC or GAL, m/s^2, ...:
// acceleration_units.hpp) are converted to g.
// Any problem (empty file, no NPTS/DT line, a non-numeric field, fewer or more values than
// NPTS) is an InputError naming the file and the line.
#pragma once

#include <string>

#include "control/reference/reference.hpp"

namespace shake::control {

struct GroundMotion {
  std::string file;
  std::string title;  ///< line 2: event, station, component
  std::string units;  ///< units as written in the file, e.g. "G"
  int npts = 0;
  double dt_s = 0.0;
  Eigen::VectorXd g;  ///< acceleration in g
  [[nodiscard]] double duration_s() const { return npts * dt_s; }
  [[nodiscard]] double peak_g() const { return g.size() ? g.cwiseAbs().maxCoeff() : 0.0; }
};

GroundMotion load_at2(const std::string& path);

/// Same from text; `name` stands for the file in messages.
GroundMotion parse_at2(const std::string& text, const std::string& name);

/// The record as a Record for conditioning.
Record to_record(const GroundMotion& motion);

}  // namespace shake::control
