// `shaketabled --loopback`: each output the lab wired back to a spare input
// (backend.comedi.loopback) is written at test voltages across the range both channels
// share, and read back, through the boards' own converters and calibration. It is the first
// power-on's check that what the software writes is what leaves the board: the channel map,
// the calibration applied, the code range clamped (a full-negative command that wrapped to
// full positive would read +10 V for -9 V), with the daemon stopped and the pump off.
//
// Refused, with nothing written, while the supply transducer reads over a tenth of the low
// stage's pressure: the outputs are valve commands. The servo loop does not run,
// so the heartbeat stops and the watchdog relay drops the amplifiers' enable as well (the
// valve pins are measured before the amplifiers). Every output is back in its safe state
// (valves at null, no pressure) after each point and at the end.
#pragma once

#include <string>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::hal {

struct LoopbackPoint {
  double written_v = 0, read_v = 0;
  bool ok = false;
};

struct LoopbackPair {
  std::string key, output_key, input_place;
  double tolerance_v = 0;
  std::vector<LoopbackPoint> points;
  bool ok = false;
};

struct LoopbackResult {
  bool ok = false;  ///< every point of every pair within its tolerance
  std::vector<LoopbackPair> pairs;
  std::string text;  ///< the report, or why nothing was measured
};

/// The volts a loopback is tested at: four across the span both ranges share (5, 27.5, 72.5
/// and 95 % of it) and the output's safe state, in that order, the safe state in the middle.
std::vector<double> loopback_test_volts(double lo_v, double hi_v, double null_v);

/// Non-RT. The rig must be of kind comedi; its pacing is taken as software (no acquisition
/// runs on the boards). `sysfs_root` as ComediBackend::set_sysfs_root.
LoopbackResult run_loopback(const config::RigConfig& rig, const std::string& sysfs_root = "");

}  // namespace shake::hal
