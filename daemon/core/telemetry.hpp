// The one consumer of the servo thread's rings: drains the SampleRing and fans its records
// out to the `monitor` streams (monitor_stream.hpp: decimated, only the chosen signals, what
// is lost counted), and drains the LoopEventRing into the log. The RT thread never waits for
// it: when this thread falls behind, the ring drops records and counts them (`gaps`), the
// loop runs on, and every stream that wanted a dropped tick says so.
//
// Streams are added and removed through a short queue (the socket thread never waits for a
// fan-out in progress); the streams themselves are this thread's alone. Each round asks the
// socket server how much each connection can still take, so that a slow client's samples are
// counted lost here instead of growing a queue, and costs nothing to format.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <map>
#include <mutex>
#include <thread>
#include <variant>
#include <vector>

#include "daemon/core/monitor_stream.hpp"
#include "daemon/lib/socket_server.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {

class Telemetry {
 public:
  /// Monitor streams one connection may have open at once.
  static constexpr std::size_t kMaxMonitorsPerConnection = 8;

  Telemetry(RigSession& session, SocketServer& server);
  ~Telemetry();
  Telemetry(const Telemetry&) = delete;
  Telemetry& operator=(const Telemetry&) = delete;

  void start();
  /// Drains what is left, ends every stream with its monitor_end, and joins (after the servo
  /// thread stopped).
  void stop();

  /// Any thread. The caller checks monitors_of() against kMaxMonitorsPerConnection first.
  /// After stop() the stream gets its monitor_end ("shutdown") at once.
  void add_monitor(MonitorSpec request);
  /// Any thread: the connection is gone; its streams end without a word.
  void remove(ConnectionId id);
  /// Any thread: the streams `id` has open (or asked for).
  [[nodiscard]] std::size_t monitors_of(ConnectionId id) const;

  /// The largest |valve command| of the last record drained (null valves: 0).
  [[nodiscard]] double last_max_valve() const { return last_max_valve_.load(); }
  [[nodiscard]] std::uint64_t records() const { return records_.load(); }
  [[nodiscard]] std::uint64_t gaps() const { return gaps_.load(); }

 private:
  using Op = std::variant<MonitorSpec, ConnectionId>;  ///< add a stream | remove a connection
  struct Active {
    MonitorStream stream;
    std::chrono::steady_clock::time_point wall_end{};  ///< with a duration: the wall bound
    std::size_t* room = nullptr;  ///< its connection's room this round (rooms_)
    bool gone = false;            ///< the connection refused a send: it is closed
  };

  /// Hands the stream's lines to the socket server; false when the connection is gone.
  bool send_batch(Active& a);

  void loop();
  void take_ops();
  void refresh_rooms();
  std::size_t drain(std::size_t max_records);
  void feed(const SampleRecord& r, const RunTarget* target);
  void flush_monitors(bool final_pass);
  void drain_loop_events();
  void forget(ConnectionId id);

  RigSession& session_;
  SocketServer& server_;
  const double fs_hz_;
  std::thread thread_;
  std::atomic<bool> quit_{false};

  mutable std::mutex ops_mutex_;  ///< ops_, counts_ and stopped_
  std::vector<Op> ops_;
  std::map<ConnectionId, std::size_t> counts_;
  bool stopped_ = false;  ///< no thread takes ops any more: a new stream ends at once

  // the telemetry thread's own (and stop()'s, after the join)
  std::list<Active> monitors_;
  std::map<ConnectionId, std::size_t> rooms_;
  std::vector<Op> taken_;
  std::uint64_t last_seq_ = 0;
  bool have_seq_ = false;

  std::atomic<double> last_max_valve_{0};
  std::atomic<std::uint64_t> records_{0};
  std::atomic<std::uint64_t> gaps_{0};
};

}  // namespace shake::daemon
