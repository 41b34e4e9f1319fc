// A measured frequency response (drive -> response) with its coherence and metadata.
//
// H(f) maps the drive spectrum to the response spectrum, Y(f) = H(f) X(f): on this rig the
// drive is the DOF displacement command (m) and the response the table acceleration (g), so
// H is in g per metre and grows like (2 pi f)^2 below the oil-column resonance.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "control/signal/spectra.hpp"

namespace shake::control {

struct Frf {
  std::vector<std::string> outputs, inputs;  ///< channel names, e.g. X1..Z2 (response / drive)
  double fs_hz = 0.0;                        ///< sampling rate of the identification run
  int segment = 0;                           ///< Welch segment length, samples
  std::array<double, 2> band_hz{0.0, 0.0};   ///< band the excitation covered
  std::string rig;                           ///< description of the rig (and specimen)
  Eigen::VectorXd f_hz;                      ///< the Welch grid
  LineMatrices h;                            ///< outputs x inputs per line
  Eigen::MatrixXd coherence;                 ///< outputs x lines, multiple coherence
};

}  // namespace shake::control
