// Who may move the table: root, the daemon's own user, the configured users and members of the
// configured groups.
#pragma once

#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "daemon/lib/socket_server.hpp"

namespace shake::daemon {

/// True when `peer` may send commands that move the table: root, the daemon's own user,
/// daemon.motion_users and members of daemon.motion_groups.
bool may_move(const PeerCredentials& peer, const config::DaemonConfig& daemon);

}  // namespace shake::daemon
