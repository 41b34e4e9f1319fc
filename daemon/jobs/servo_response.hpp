// Closed-loop response of one table DOF on the simulated rig, by stepped sines.
//
// The tuning procedure of the servo gains (docs/servo.md, "Servo tuning") measures, per
// translational DOF with the specimen on, the displacement response q_measured / q_command at a set
// of frequencies; the bandwidth is the first frequency where |H| falls 3 dB below its 1 Hz value,
// the peaking the largest |H| over it, in dB. Runs in virtual time on a private SimBackend.
#pragma once

#include <array>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::daemon {

struct SineResponse {
  double f_hz = 0;
  double gain = 0;       ///< |Q_measured / Q_command|
  double phase_deg = 0;  ///< of Q_measured / Q_command
};

struct DofResponseSpec {
  int table = 0;  ///< table whose response is measured
  config::Dof dof = config::Dof::X;
  /// Drive the DOF of every table in phase (how the rig is used: a specimen spanning both
  /// tables is stretched by any relative motion, which loads the actuators).
  bool all_tables = true;
  std::vector<double> f_hz;
  double amplitude_m = 0.002;
  int ramp_cycles = 3;     ///< soft start of each sine
  int measure_cycles = 4;  ///< cycles the DFT is taken over, after the ramp and a settling cycle
};

std::vector<SineResponse> measure_dof_response(const config::RigConfig& rig,
                                               const DofResponseSpec& spec);

struct BandwidthFigures {
  double bandwidth_hz = 0;  ///< first -3 dB crossing against the lowest frequency (interpolated)
  double peaking_db = 0;    ///< max |H| against the lowest frequency
};
BandwidthFigures bandwidth_of(const std::vector<SineResponse>& response);

/// Large-signal check of the inner loop: the tables play an anti-phase multi-sine (1, 3, 7 Hz)
/// in x, y and z at `peak_g`; returns, per DOF x y z of table 1, the RMS of the measured
/// acceleration above 40 Hz over the RMS below (a ringing loop shows up as a large ratio).
std::array<double, 3> high_frequency_ratio(const config::RigConfig& rig, double peak_g = 0.4,
                                           double seconds = 8.0);
}  // namespace shake::daemon
