// `shaketabled --probe`: the boards of a Comedi rig, their subdevices and ranges, each mapped
// channel's calibration and one reading of every input in volts and in its unit. Opens the
// boards read-only: nothing is written, no valve moves, no digital line changes direction.
#pragma once

#include <optional>
#include <string>

#include "config/rig_config.hpp"

namespace shake::hal {

struct ProbeResult {
  bool ok = false;
  std::string text;  ///< the report, or why the boards could not be probed
};

/// Non-RT. The rig must be of kind comedi.
ProbeResult probe_comedi(const config::RigConfig& rig);

class ComediBackend;
struct SensorFrame;
/// The tools that run without the daemon (--probe, --loopback): `b` configured for `rig` and
/// its inputs read once into `frame`. Nothing, or what failed. Non-RT.
std::optional<std::string> configure_and_read(ComediBackend& b, const config::RigConfig& rig,
                                              SensorFrame& frame);

}  // namespace shake::hal
