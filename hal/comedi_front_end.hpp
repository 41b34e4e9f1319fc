// The front end of the mapped channels, checked across the whole map at configure: no channel
// used by two keys, differential pairs whole (the partner channel used by nothing else, a
// pair's negative input never used as a channel of its own), and digital lines that the
// board's connector carries. Per channel (check_channel): the analogue reference against the
// subdevice's flags, and a range in volts. Non-RT; every finding names its key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::hal {

struct ChannelUse {
  std::string where;   ///< "rig.yaml:120: backend.comedi.pressure_inputs[3] (T1_Z1)"
  std::string device;  ///< "/dev/comedi2"
  std::string driver;  ///< "ni_pcimio"
  std::string board;   ///< "pci-6225"
  int subdevice = 0;
  int channel = 0;
  bool analog = true;
  config::ComediAref aref = config::ComediAref::Ground;  ///< analogue only
};

/// The negative input of `channel`'s differential pair on `driver`, or nullopt when the
/// driver's pairing is not known here. NI E and M series (ni_pcimio, ni_atmio, ni_mio_cs):
/// AI n with AI n+8 in each bank of 16 (so AI 8-15 are the negative inputs of AI 0-7);
/// Advantech PCI-1710 (adv_pci1710): an even channel with the odd one above it. A channel
/// that is itself a pair's negative input returns -1.
std::optional<int> differential_partner(const std::string& driver, int channel);

/// The lines of a digital subdevice that `board`'s connector carries, where the driver
/// advertises more: the PCI-6225's port 0 has 8 lines (P0.0-7; NI 622x specifications),
/// while ni_pcimio.c gives every M-series board num_p0_dio_channels = 32.
std::optional<int> wired_digital_lines(const std::string& board);

/// Every conflict in the map, each naming both keys where two are involved.
std::vector<std::string> check_front_end(const std::vector<ChannelUse>& uses);

}  // namespace shake::hal
