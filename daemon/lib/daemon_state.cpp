#include "daemon/lib/daemon_state.hpp"

#include <array>
#include <utility>

namespace shake::daemon {

const char* state_name(DaemonState s) {
  switch (s) {
    case DaemonState::Idle:
      return "idle";
    case DaemonState::Armed:
      return "armed";
    case DaemonState::Running:
      return "running";
    case DaemonState::Computing:
      return "computing";
    case DaemonState::Fault:
      return "fault";
  }
  return "?";
}

namespace {

constexpr std::uint8_t bit(DaemonState s) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
}
constexpr std::uint8_t kAny = 0x1F;
constexpr std::uint8_t kIdle = bit(DaemonState::Idle);
constexpr std::uint8_t kArmed = bit(DaemonState::Armed);
constexpr std::uint8_t kBusy = bit(DaemonState::Running) | bit(DaemonState::Computing);
constexpr std::uint8_t kFault = bit(DaemonState::Fault);

struct Rule {
  std::string_view command;
  std::uint8_t allowed;
  const char* needs;  ///< what the operator has to do first, for the refusal message
};

constexpr std::array<Rule, 15> kRules = {{
    {"status", kAny, ""},
    {"subscribe", kAny, ""},
    {"monitor", kAny, ""},
    {"set", kIdle | kArmed | kBusy, "reset the fault first"},
    {"hydraulics", kIdle | kArmed | kFault, "stop the run first"},
    {"identify", kArmed, "needs hydraulics on at high pressure and no job running"},
    {"play", kArmed, "needs hydraulics on at high pressure and no job running"},
    {"iterate", kArmed, "needs hydraulics on at high pressure and no job running"},
    {"campaign", kArmed, "needs hydraulics on at high pressure and no job running"},
    {"stop", kBusy, "nothing is running"},
    {"abort", kArmed | kBusy, "the table is not under servo control"},
    {"reset", kFault, "there is no fault to reset"},
    {"save-frf", kIdle | kArmed | kBusy, "reset the fault first"},
    {"load-frf", kIdle | kArmed, "not while a job runs"},
    {"load-reference", kIdle | kArmed, "not while a job runs"},
}};

}  // namespace

std::optional<std::string> refusal(DaemonState state, std::string_view command) {
  for (const Rule& r : kRules) {
    if (r.command != command) continue;
    if ((r.allowed & bit(state)) != 0) return std::nullopt;
    return "'" + std::string(command) + "' is not allowed in state " + state_name(state) + ": " +
           r.needs;
  }
  return "'" + std::string(command) + "' has no state rule";
}

}  // namespace shake::daemon
