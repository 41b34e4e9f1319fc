// The one consumer of the servo thread's rings: drains the SampleRing and fans its records
// out to the `monitor` streams (decimated, only the chosen signals), and drains the
// LoopEventRing into the log. The RT thread never waits for it: when this thread falls
// behind, the ring drops records and counts them (`gaps`), the loop runs on.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/core/signal_select.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {

struct MonitorRequest {
  ConnectionId connection = 0;
  std::vector<std::string> names;
  std::vector<SignalRef> signals;
  std::uint64_t decimation = 1;      ///< every n-th tick
  std::optional<double> duration_s;  ///< rig time, bounded by the same wall time
};

class Telemetry {
 public:
  Telemetry(RigSession& session, SocketServer& server);
  ~Telemetry();
  Telemetry(const Telemetry&) = delete;
  Telemetry& operator=(const Telemetry&) = delete;

  void start();
  /// Drains what is left and joins (after the servo thread stopped).
  void stop();

  void add_monitor(MonitorRequest request);
  void remove(ConnectionId id);

  /// The largest |valve command| of the last record drained (null valves: 0).
  [[nodiscard]] double last_max_valve() const { return last_max_valve_.load(); }
  [[nodiscard]] std::uint64_t records() const { return records_.load(); }
  [[nodiscard]] std::uint64_t gaps() const { return gaps_.load(); }

 private:
  struct Monitor {
    MonitorRequest request;
    std::uint64_t next_tick = 0;
    std::uint64_t end_tick = 0;  ///< 0: until disconnect
    std::chrono::steady_clock::time_point wall_end{};
    bool started = false;
    std::uint64_t sent = 0;
    std::string batch;
  };

  void loop();
  bool drain_once();
  void feed(const SampleRecord& r);
  void flush_monitors(bool final_pass);
  void drain_loop_events();

  RigSession& session_;
  SocketServer& server_;
  std::thread thread_;
  std::atomic<bool> quit_{false};
  std::mutex mutex_;  ///< monitors_
  std::list<Monitor> monitors_;
  std::uint64_t last_seq_ = 0;
  bool have_seq_ = false;
  std::atomic<double> last_max_valve_{0};
  std::atomic<std::uint64_t> records_{0};
  std::atomic<std::uint64_t> gaps_{0};
};

}  // namespace shake::daemon
