// Checks that span several keys (unique names, indices in range, geometry of full rank).
#pragma once

#include <yaml-cpp/yaml.h>

#include "config/rig_config.hpp"
#include "config/yaml_reader.hpp"

namespace shake::config {

/// Cross-field validation of a rig whose keys have each been read; normalises actuator
/// directions and resolves fault actuator names. `top` gives the positions for messages.
void validate_rig(const YAML::Node& top, RigConfig& rig, YamlContext& ctx);

}  // namespace shake::config
