// The daemon's operating states, as the protocol names them.
//
//   Idle            hydraulics off; valves at null
//   Pressurising    `hydraulics on` is raising the supply (low stage, dwell, high stage);
//                   `abort` and `hydraulics off` cancel it at once
//   Armed           high pressure, servo holding position; ready for a job
//   Running         a job's run is playing (identification, learning, control, play)
//   Computing       a job works between runs; the table holds position
//   Depressurising  valves going to null, then the supply ramping down
//   Fault           latched by the servo thread with its reason until `reset`
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>

namespace shake::protocol {

enum class DaemonState : std::uint8_t {
  Idle,
  Pressurising,
  Armed,
  Running,
  Computing,
  Depressurising,
  Fault,
};
inline constexpr int kStateCount = 7;

const char* state_name(DaemonState s);

/// A set of states, as the command table states where a command is allowed.
class StateSet {
 public:
  constexpr StateSet() = default;
  constexpr StateSet(std::initializer_list<DaemonState> states) {
    for (DaemonState s : states) bits_ |= bit(s);
  }
  static constexpr StateSet all() { return StateSet(kAllBits); }
  [[nodiscard]] constexpr bool contains(DaemonState s) const { return (bits_ & bit(s)) != 0; }
  [[nodiscard]] constexpr bool is_all() const { return bits_ == kAllBits; }
  [[nodiscard]] constexpr bool empty() const { return bits_ == 0; }
  /// "idle, armed" (or "any state").
  [[nodiscard]] std::string describe() const;

 private:
  static constexpr std::uint8_t kAllBits = (1u << kStateCount) - 1;
  constexpr explicit StateSet(std::uint8_t bits) : bits_(bits) {}
  static constexpr std::uint8_t bit(DaemonState s) {
    return static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
  }
  std::uint8_t bits_ = 0;
};

}  // namespace shake::protocol
