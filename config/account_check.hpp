// The accounts a rig file names (daemon.socket_group, motion_users, motion_groups) checked
// against this machine's user and group databases.
//
// Apart from load_rig_config on purpose: offline tools (`shakectl reference build --config`)
// read the target PC's rig file on machines that lack its accounts; shaketabled checks them
// at start-up and in --check-config, the same way in both.
#pragma once

#include <vector>

#include "config/diagnostic.hpp"
#include "config/rig_config.hpp"

namespace shake::config {

/// One diagnostic per name that does not exist here, with the file, line and key
/// (`daemon.motion_groups[1]`); empty when every account exists.
std::vector<Diagnostic> check_accounts(const RigConfig& rig);

}  // namespace shake::config
