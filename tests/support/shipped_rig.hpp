// The rigs shipped in config/, loaded as the daemon loads them (for tests of every layer).
#pragma once

#include <string>

#include "config/load.hpp"

namespace shake::test {

inline config::RigConfig shipped_rig(const std::string& name = "sim.yaml") {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + name);
}

/// config/sim.yaml, loaded once per test program, for the tests that only read it.
inline const config::RigConfig& sim_rig() {
  static const config::RigConfig rig = shipped_rig();
  return rig;
}

}  // namespace shake::test
