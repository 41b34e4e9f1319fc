#include "hal/comedi_front_end.hpp"

#include <map>
#include <tuple>

#include "hal/comedi_startup_check.hpp"

namespace shake::hal {

namespace {

std::string place(const ChannelUse& u) {
  return channel_place(u.device, u.subdevice, u.channel);
}

}  // namespace

std::optional<int> differential_partner(const std::string& driver, int channel) {
  if (driver == "ni_pcimio" || driver == "ni_atmio" || driver == "ni_mio_cs") {
    return channel % 16 < 8 ? channel + 8 : -1;
  }
  if (driver == "adv_pci1710") return channel % 2 == 0 ? channel + 1 : -1;
  return std::nullopt;
}

std::optional<int> wired_digital_lines(const std::string& board) {
  if (board == "pci-6225") return 8;
  return std::nullopt;
}

std::vector<std::string> check_front_end(const std::vector<ChannelUse>& uses) {
  std::vector<std::string> problems;
  // (device, analog, subdevice, channel) -> the first key that uses it.
  using Slot = std::tuple<std::string, bool, int, int>;
  std::map<Slot, const ChannelUse*> taken;
  for (const auto& u : uses) {
    const auto [it, fresh] = taken.emplace(Slot{u.device, u.analog, u.subdevice, u.channel}, &u);
    if (!fresh) {
      problems.push_back(u.where + ": " + place(u) + " is already used by " + it->second->where);
    }
  }
  for (const auto& u : uses) {
    if (!u.analog) {
      const auto lines = wired_digital_lines(u.board);
      if (lines && u.channel >= *lines) {
        problems.push_back(u.where + ": " + place(u) + ": the " + u.board + "'s connector has " +
                           std::to_string(*lines) + " lines on this port (0-" +
                           std::to_string(*lines - 1) + "), though its driver (" + u.driver +
                           ") lists more channels");
      }
      continue;
    }
    if (u.aref != config::ComediAref::Differential) continue;
    const auto partner = differential_partner(u.driver, u.channel);
    if (!partner) continue;
    if (*partner < 0) {
      problems.push_back(u.where + ": " + place(u) + ": differential on channel " +
                         std::to_string(u.channel) + ", which on " + u.driver +
                         " is the negative input of another channel's pair");
      continue;
    }
    const auto other = taken.find(Slot{u.device, true, u.subdevice, *partner});
    if (other != taken.end()) {
      problems.push_back(u.where + ": " + place(u) + ": its differential pair takes channel " +
                         std::to_string(*partner) + ", which " + other->second->where + " uses");
    }
  }
  return problems;
}

}  // namespace shake::hal
