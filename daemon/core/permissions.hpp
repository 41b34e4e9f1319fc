// Who may move the table: root, the configured users and members of the configured groups.
#pragma once

#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "daemon/lib/socket_server.hpp"

namespace shake::daemon {

/// True when `peer` may send commands that move the table (daemon.motion_users/groups).
bool may_move(const PeerCredentials& peer, const config::DaemonConfig& daemon);

}  // namespace shake::daemon
