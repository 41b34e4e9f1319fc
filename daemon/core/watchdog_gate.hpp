// When may the supervisor ping systemd's watchdog? Only while the servo loop makes progress.
//
// The servo thread's tick counter is sampled at each ping opportunity. A counter that moved
// is progress; one that stood still longer than `progress_s` is a stuck loop, and the pings
// stop so that systemd kills and restarts the daemon, which starts with the valves at null.
// Until then a DAQ output holds its last value: stopping the table in an emergency is the
// hydraulics' interlock's job, outside this process. In virtual time an idle
// station sleeps by design (simulated time stands still without work), so a station with no
// run counts as waiting, not stuck.
#pragma once

#include <cstdint>

namespace shake::daemon {

class WatchdogGate {
 public:
  WatchdogGate(double progress_s, std::uint64_t ticks, double now_s)
      : progress_s_(progress_s), last_ticks_(ticks), last_progress_s_(now_s) {}

  /// `ticks`: the servo loop's counter now; `idle_virtual`: virtual time with no run.
  bool may_ping(std::uint64_t ticks, double now_s, bool idle_virtual) {
    if (ticks != last_ticks_) {
      last_ticks_ = ticks;
      last_progress_s_ = now_s;
      return true;
    }
    if (idle_virtual) return true;
    return now_s - last_progress_s_ <= progress_s_;
  }

 private:
  double progress_s_;
  std::uint64_t last_ticks_;
  double last_progress_s_;
};

}  // namespace shake::daemon
