// The start-up check of the Comedi backend: is each device the board the config expects, and
// does each mapped channel exist with the configured range on a subdevice of the right type?
// Each function returns every mismatch it finds (empty: all as expected). Non-RT.
#pragma once

#include <comedilib.h>

#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::hal {

enum class ChannelKind { AnalogIn, AnalogOut, DigitalIn, DigitalOut };

/// Driver and board names of `dev` against `expect` (names left empty are not checked).
std::vector<std::string> check_device(comedi_t* dev, const config::ComediDeviceExpect& expect);

/// The PCI address of the board behind `device_path` (/dev/comediN), read from
/// `sysfs_root`/sys/class/comedi/comediN/device, against `want`: nullopt when it matches,
/// else what is there ("the board at 0000:04:00.0, ...").
std::optional<std::string> check_pci_slot(const std::string& device_path, const std::string& want,
                                          const std::string& sysfs_root);

/// Subdevice type, channel count and range index of one mapped channel; for an analogue one
/// also its reference (`aref`) against the subdevice's flags (SDF_GROUND, SDF_COMMON,
/// SDF_DIFF, SDF_OTHER) and its range's unit (volts: the config's scales are per volt, and
/// ni_670x, for one, lists 0-20 mA ranges).
std::vector<std::string> check_channel(comedi_t* dev, unsigned subdevice, unsigned channel,
                                       unsigned range, ChannelKind kind,
                                       config::ComediAref aref = config::ComediAref::Ground);

/// A range that is not in volts (ni_670x's 0-20 mA outputs, say), named; nullopt for volts.
std::optional<std::string> range_unit_problem(const comedi_range& r, unsigned index);

/// The config's name of an analogue reference ("ground", "common", "differential", "other").
const char* aref_name(config::ComediAref aref);
/// comedilib's AREF_ value of an analogue reference, for CR_PACK.
unsigned comedi_aref(config::ComediAref aref);
/// "/dev/comedi2 subdevice 0 channel 5", as every finding names a channel.
std::string channel_place(const std::string& device, int subdevice, int channel);

/// comedilib's name of a subdevice type (COMEDI_SUBD_AI -> "analog input").
const char* subdevice_type_name(int type);

}  // namespace shake::hal
