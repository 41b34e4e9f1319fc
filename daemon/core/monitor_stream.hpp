// One `monitor` stream: the ticks it samples, the lines it owes its connection, and what it
// lost on the way. Telemetry-thread only; pure (no socket, no clock), so tests drive it with
// records and room as they like.
//
// The stream samples a fixed grid: every `decimation`-th tick from the first record it sees,
// until `duration_s` of rig time (or forever). Each grid tick becomes a sample line or is
// counted lost, never both and never neither:
//   - lost by the ring: the servo thread's sample ring dropped it (the telemetry thread fell
//     behind; the ticks are missing between two records);
//   - lost by the client: its connection had no room (the client reads too slowly).
// A run of lost samples is told by one gap line before the next sample (or before
// monitor_end), and monitor_end carries the totals:
//   {"event":"sample","tick":T,"t_s":S,"values":[...]}
//   {"event":"gap","from_tick":T,"ticks":N,"samples":K,"ring":R,"client":C}   (K = R + C,
//        N = K * decimation: ticks [T, T + N) of the grid are missing)
//   {"event":"monitor_end","samples":n,"lost":k,"lost_ring":r,"lost_client":c,"gaps":g,
//        "reason":"duration"|"shutdown"}
// Sample lines are written with std::to_chars into the stream's reused batch (no JSON
// objects, no allocation once the batch has grown).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/core/signal_select.hpp"
#include "daemon/lib/socket_server.hpp"

namespace shake::daemon {

/// A `monitor` request resolved against the rig: its signals bound, its decimation fixed.
struct MonitorSpec {
  ConnectionId connection = 0;
  std::vector<std::string> names;
  std::vector<SignalRef> signals;
  std::uint64_t decimation = 1;      ///< every n-th tick
  std::optional<double> duration_s;  ///< rig time, bounded by the same wall time
};

struct MonitorTotals {
  std::uint64_t samples = 0;      ///< sample lines written
  std::uint64_t lost_ring = 0;    ///< grid ticks the sample ring dropped
  std::uint64_t lost_client = 0;  ///< samples the connection had no room for
  std::uint64_t gaps = 0;         ///< gap lines written
  [[nodiscard]] std::uint64_t lost() const { return lost_ring + lost_client; }
};

class MonitorStream {
 public:
  MonitorStream(MonitorSpec request, double fs_hz);

  [[nodiscard]] ConnectionId connection() const { return request_.connection; }
  [[nodiscard]] const MonitorSpec& request() const { return request_; }

  /// One record; records come in tick order, and ticks missing since the previous one were
  /// dropped by the ring. `room` is what the connection may still take (shared by all its
  /// streams): a line is written only within it, and what is written is taken off it.
  void feed(const SampleRecord& r, std::size_t& room, const RunTarget* target = nullptr);

  /// Every grid tick of the duration is written or counted.
  [[nodiscard]] bool rig_done() const { return end_tick_ && next_tick_ >= *end_tick_; }
  /// Writes the pending gap and monitor_end (`reason`: "duration" or "shutdown").
  void finish(const char* reason);

  /// The lines written since the caller last took them (then clear it: the capacity stays).
  [[nodiscard]] std::string& batch() { return batch_; }
  [[nodiscard]] const MonitorTotals& totals() const { return totals_; }

 private:
  struct Gap {
    std::uint64_t from_tick = 0;
    std::uint64_t ring = 0;
    std::uint64_t client = 0;
    [[nodiscard]] std::uint64_t samples() const { return ring + client; }
  };

  void lose(std::uint64_t from_tick, std::uint64_t samples, bool by_ring);
  void write_gap();
  void write_sample(const SampleRecord& r, const RunTarget* target);

  MonitorSpec request_;
  double fs_hz_;
  std::size_t line_bound_;  ///< the longest a sample line and a gap line before it can be
  bool started_ = false;
  std::uint64_t next_tick_ = 0;  ///< the next grid tick
  std::optional<std::uint64_t> end_tick_;
  Gap gap_;
  MonitorTotals totals_;
  std::string batch_;
};

}  // namespace shake::daemon
