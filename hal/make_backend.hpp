// Picks the backend that config backend.kind names (sim or comedi), unconfigured: the caller
// then calls configure(rig) and handles its error message. Non-RT.
#pragma once

#include <memory>

#include "config/rig_config.hpp"
#include "hal/backend.hpp"

namespace shake::hal {

std::unique_ptr<Backend> make_backend(const config::RigConfig& rig);

}  // namespace shake::hal
