// A period source other than the clock: hardware whose own timer ends each period (a DAQ
// board's hardware-timed scan). The periodic loop waits on it in place of clock_nanosleep.
#pragma once

#include <cstdint>

namespace shake::daemon::rt {

/// What one wait for the hardware's next period found.
struct Pace {
  /// false: the hardware did not pace this period (not running, being reconfigured, failed);
  /// the loop sleeps on its own clock instead, so the tick still runs and can hold the rig safe.
  bool paced = false;
  /// The wait blocked: the period began while the loop waited (the loop woke at its start).
  bool waited = false;
  /// Periods the hardware completed before this one that the loop did not take (missed).
  std::uint64_t skipped = 0;
};

class Pacer {
 public:
  Pacer() = default;
  Pacer(const Pacer&) = delete;
  Pacer& operator=(const Pacer&) = delete;
  virtual ~Pacer() = default;

  /// Blocks until the next period has begun (at most a bounded time: a stalled source fails
  /// the wait instead of hanging the loop). Called only by the loop's thread.
  /// \note real-time safe.
  virtual Pace wait_next_period() noexcept = 0;
};

}  // namespace shake::daemon::rt
