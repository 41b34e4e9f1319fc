// What a table run is for: one name for the servo thread, the jobs and the drive iteration.
//
// The values of Learning and Control are stored in iteration state files (state_file.hpp):
// never renumber them.
#pragma once

#include <cstdint>

namespace shake::control {

enum class RunKind : std::uint8_t {
  Learning = 0,        ///< adaptive iteration: probes the plant with a small step
  Control = 1,         ///< plays the corrected drive of an iteration
  Play = 2,            ///< `play`: the current drive once
  Noise = 3,           ///< identification: the table holds still, the background is recorded
  Identification = 4,  ///< identification: random excitation
  Friction = 5,        ///< `friction`: the slow triangles that measure the actuators' friction
};

constexpr const char* run_kind_name(RunKind k) {
  switch (k) {
    case RunKind::Learning:
      return "learning";
    case RunKind::Control:
      return "control";
    case RunKind::Play:
      return "play";
    case RunKind::Noise:
      return "noise";
    case RunKind::Identification:
      return "identification";
    case RunKind::Friction:
      return "friction";
  }
  return "?";
}

}  // namespace shake::control
