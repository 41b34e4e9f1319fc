// A short human-readable description of a validated rig (printed by --check-config).
#pragma once

#include <string>

#include "config/rig_config.hpp"

namespace shake::config {

std::string describe_rig(const RigConfig& rig);

}  // namespace shake::config
