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
  /// The servo's DOF acceleration (m/s^2, rad/s^2) to the channel's unit: 1/g for a
  /// translation, 1 for a rotation (its channel is in rad/s^2).
  std::array<double, kMaxChannels> response_scale{};

  /// Non-RT: the rig's channels (at most kMaxChannels).
  static ChannelMap from_config(const config::RigConfig& rig) {
    ChannelMap m;
    m.count = std::min(static_cast<int>(rig.channels.size()), kMaxChannels);
    for (int c = 0; c < m.count; ++c) {
      const auto k = static_cast<std::size_t>(c);
      m.table[k] = rig.channels[k].table;
      m.dof[k] = static_cast<int>(rig.channels[k].dof);
      m.response_scale[k] = config::is_rotation(rig.channels[k].dof) ? 1.0 : 1.0 / rig.gravity_mps2;
    }
    return m;
  }
};

}  // namespace shake::daemon
