// Cross-field checks of the `safety:` section against the rest of the rig.
#pragma once

#include <yaml-cpp/yaml.h>

#include "config/rig_config.hpp"
#include "config/yaml_reader.hpp"

namespace shake::config {

/// Runtime limits below the pre-run limits (a drive that passes its check would trip), a
/// stroke trip line inside the displacement limit, `stop` on a lying sensor, filters beyond
/// the Nyquist rate.
void check_safety(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx);

}  // namespace shake::config
