#include "daemon/protocol/states.hpp"

namespace shake::protocol {

const char* state_name(DaemonState s) {
  switch (s) {
    case DaemonState::Idle:
      return "idle";
    case DaemonState::Pressurising:
      return "pressurising";
    case DaemonState::Armed:
      return "armed";
    case DaemonState::Running:
      return "running";
    case DaemonState::Computing:
      return "computing";
    case DaemonState::Depressurising:
      return "depressurising";
    case DaemonState::Fault:
      return "fault";
  }
  return "?";
}

std::string StateSet::describe() const {
  if (is_all()) return "any state";
  std::string out;
  for (int i = 0; i < kStateCount; ++i) {
    const auto s = static_cast<DaemonState>(i);
    if (!contains(s)) continue;
    out += (out.empty() ? "" : ", ") + std::string(state_name(s));
  }
  return out.empty() ? "no state" : out;
}

}  // namespace shake::protocol
