#include "hal/comedi_startup_check.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace shake::hal {

const char* subdevice_type_name(int type) {
  switch (type) {
    case COMEDI_SUBD_UNUSED:
      return "unused";
    case COMEDI_SUBD_AI:
      return "analog input";
    case COMEDI_SUBD_AO:
      return "analog output";
    case COMEDI_SUBD_DI:
      return "digital input";
    case COMEDI_SUBD_DO:
      return "digital output";
    case COMEDI_SUBD_DIO:
      return "digital I/O";
    case COMEDI_SUBD_COUNTER:
      return "counter";
    case COMEDI_SUBD_TIMER:
      return "timer";
    case COMEDI_SUBD_MEMORY:
      return "memory";
    case COMEDI_SUBD_CALIB:
      return "calibration";
    case COMEDI_SUBD_PROC:
      return "processor";
    case COMEDI_SUBD_SERIAL:
      return "serial";
    case COMEDI_SUBD_PWM:
      return "pwm";
    default:
      return "unknown";
  }
}

std::vector<std::string> check_device(comedi_t* dev, const config::ComediDeviceExpect& expect) {
  std::vector<std::string> problems;
  const auto compare = [&](const char* what, const std::string& want, const char* got) {
    if (want.empty()) return;
    const std::string have = got != nullptr ? got : "(none)";
    if (have != want) {
      problems.push_back(std::string(what) + " is '" + have + "', the config expects '" + want +
                         "'");
    }
  };
  compare("driver", expect.driver, comedi_get_driver_name(dev));
  compare("board", expect.board, comedi_get_board_name(dev));
  return problems;
}

namespace {

/// Each reference once: comedilib's AREF_ for a chanspec, the subdevice flag that offers it,
/// and the config's name (config/comedi_read.cpp reads those names).
struct ArefInfo {
  config::ComediAref aref;
  unsigned comedi;
  int flag;
  const char* name;
};
constexpr ArefInfo kArefs[] = {
    {config::ComediAref::Ground, AREF_GROUND, SDF_GROUND, "ground"},
    {config::ComediAref::Common, AREF_COMMON, SDF_COMMON, "common"},
    {config::ComediAref::Differential, AREF_DIFF, SDF_DIFF, "differential"},
    {config::ComediAref::Other, AREF_OTHER, SDF_OTHER, "other"},
};

const ArefInfo& info_of(config::ComediAref aref) {
  for (const auto& i : kArefs) {
    if (i.aref == aref) return i;
  }
  return kArefs[0];
}

/// The references the subdevice's flags offer, as the config names them.
std::string offered_arefs(int flags) {
  std::string out;
  for (const auto& i : kArefs) {
    if ((flags & i.flag) != 0) out += std::string(out.empty() ? "" : ", ") + i.name;
  }
  return out.empty() ? "none" : out;
}

const char* unit_name(int unit) {
  switch (unit) {
    case UNIT_volt:
      return "V";
    case UNIT_mA:
      return "mA";
    default:
      return "no unit";
  }
}

}  // namespace

const char* aref_name(config::ComediAref aref) {
  return info_of(aref).name;
}

unsigned comedi_aref(config::ComediAref aref) {
  return info_of(aref).comedi;
}

std::string channel_place(const std::string& device, int subdevice, int channel) {
  return device + " subdevice " + std::to_string(subdevice) + " channel " + std::to_string(channel);
}

std::optional<std::string> range_unit_problem(const comedi_range& r, unsigned index) {
  if (r.unit == UNIT_volt) return std::nullopt;
  char text[160];
  std::snprintf(text, sizeof text,
                "range %u is %g to %g %s: the config's scales are per volt; "
                "choose a range in V",
                index, r.min, r.max, unit_name(static_cast<int>(r.unit)));
  return std::string(text);
}

std::optional<std::string> check_pci_slot(const std::string& device_path, const std::string& want,
                                          const std::string& sysfs_root) {
  const std::string minor = device_path.substr(device_path.rfind('/') + 1);
  const std::string link = sysfs_root + "/sys/class/comedi/" + minor + "/device";
  char target[4096];
  const ssize_t n = readlink(link.c_str(), target, sizeof target - 1);
  if (n <= 0) {
    return "pci_slot " + want + ": " + link + " names no PCI device (" + std::strerror(errno) + ")";
  }
  std::string have(target, static_cast<std::size_t>(n));
  have = have.substr(have.rfind('/') + 1);
  if (have == want) return std::nullopt;
  return "this is the board at PCI " + have + ", the config expects " + want +
         " (the minors changed order, or the board moved)";
}

std::vector<std::string> check_channel(comedi_t* dev, unsigned subdevice, unsigned channel,
                                       unsigned range, ChannelKind kind, config::ComediAref aref) {
  std::vector<std::string> problems;
  const int n_sub = comedi_get_n_subdevices(dev);
  if (n_sub < 0 || subdevice >= static_cast<unsigned>(n_sub)) {
    problems.push_back("the board has " + std::to_string(n_sub < 0 ? 0 : n_sub) +
                       " subdevices, no subdevice " + std::to_string(subdevice));
    return problems;
  }
  const int type = comedi_get_subdevice_type(dev, subdevice);
  bool type_ok = false;
  const char* want = "";
  switch (kind) {
    case ChannelKind::AnalogIn:
      type_ok = type == COMEDI_SUBD_AI;
      want = "analog input";
      break;
    case ChannelKind::AnalogOut:
      type_ok = type == COMEDI_SUBD_AO;
      want = "analog output";
      break;
    case ChannelKind::DigitalIn:
      type_ok = type == COMEDI_SUBD_DI || type == COMEDI_SUBD_DIO;
      want = "digital input or I/O";
      break;
    case ChannelKind::DigitalOut:
      type_ok = type == COMEDI_SUBD_DO || type == COMEDI_SUBD_DIO;
      want = "digital output or I/O";
      break;
  }
  if (!type_ok) {
    problems.push_back(std::string("subdevice is ") + subdevice_type_name(type) +
                       ", the config needs " + want);
    return problems;
  }
  const int n_chan = comedi_get_n_channels(dev, subdevice);
  if (n_chan < 0 || channel >= static_cast<unsigned>(n_chan)) {
    problems.push_back("the subdevice has " + std::to_string(n_chan < 0 ? 0 : n_chan) +
                       " channels, no channel " + std::to_string(channel));
    return problems;
  }
  if (kind == ChannelKind::AnalogIn || kind == ChannelKind::AnalogOut) {
    const int n_range = comedi_get_n_ranges(dev, subdevice, channel);
    if (n_range < 0 || range >= static_cast<unsigned>(n_range)) {
      problems.push_back("the channel has " + std::to_string(n_range < 0 ? 0 : n_range) +
                         " ranges, no range " + std::to_string(range));
    } else if (const comedi_range* r = comedi_get_range(dev, subdevice, channel, range)) {
      if (auto p = range_unit_problem(*r, range)) problems.push_back(*p);
    }
    const int flags = comedi_get_subdevice_flags(dev, subdevice);
    if (flags >= 0 && (flags & info_of(aref).flag) == 0) {
      problems.push_back(std::string("aref ") + aref_name(aref) +
                         ": the subdevice does not offer it (it offers " + offered_arefs(flags) +
                         ")");
    }
  }
  return problems;
}

}  // namespace shake::hal
