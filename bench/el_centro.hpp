// The shipped rigs and the El Centro 1940 reference of the bench studies (iteration_study,
// vertical_floor); the reference is the real-record test's (tests/support/el_centro_reference.hpp).
#pragma once

#include <string>

#include "config/load.hpp"
#include "support/el_centro_reference.hpp"

namespace shake::bench {

inline config::RigConfig rig_named(const std::string& name) {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + name);
}

/// The El Centro reference, written once for the benches and the tests (tests/support).
using test::el_centro_reference;

}  // namespace shake::bench
