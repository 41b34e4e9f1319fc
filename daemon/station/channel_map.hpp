// Which table and DOF each drive channel of the rig is: how a run's columns (and a sample
// record's channels) map onto the servo law's per-table telemetry. Fixed at construction.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

#include "config/rig_config.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

struct ChannelMap {
  int count = 0;
  std::array<int, kMaxChannels> table{};
  std::array<int, kMaxChannels> dof{};

  /// Non-RT: the rig's channels (at most kMaxChannels).
  static ChannelMap from_config(const config::RigConfig& rig) {
    ChannelMap m;
    m.count = std::min(static_cast<int>(rig.channels.size()), kMaxChannels);
    for (int c = 0; c < m.count; ++c) {
      const auto k = static_cast<std::size_t>(c);
      m.table[k] = rig.channels[k].table;
      m.dof[k] = static_cast<int>(rig.channels[k].dof);
    }
    return m;
  }
};

}  // namespace shake::daemon
