#include "daemon/core/permissions.hpp"

#include <unistd.h>

#include <algorithm>

namespace shake::daemon {

bool may_move(const PeerCredentials& peer, const config::DaemonConfig& daemon) {
  // Root, and the user the daemon runs as (it holds the daemon's rights already: a simulated
  // rig started by a user, on an owner-only socket, is that user's to move).
  if (peer.uid == 0 || peer.uid == geteuid()) return true;
  const auto& users = daemon.motion_users;
  if (std::find(users.begin(), users.end(), peer.user) != users.end()) return true;
  return std::any_of(peer.groups.begin(), peer.groups.end(), [&](const std::string& g) {
    return std::find(daemon.motion_groups.begin(), daemon.motion_groups.end(), g) !=
           daemon.motion_groups.end();
  });
}

}  // namespace shake::daemon
