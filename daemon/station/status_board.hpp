// What the servo station publishes every tick for any thread to read: StationStatus, through
// lock-free storage only. The scalars are relaxed atomics, each consistent on its own; the
// latched fault record, the last warning, the safety margins and the last open-loop record
// are each published whole (rt::SeqPublished), so that their fields belong together.
//
// publish() is the RT thread's (the one writer; noexcept, no allocation, no syscall, never
// waits); load() any thread's (it retries only while a publish is storing a record).
#pragma once

#include <atomic>
#include <cstdint>

#include "control/safety/safety_monitor.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/rt/seq_published.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

struct StationStatus {
  std::uint64_t tick = 0;
  double time_s = 0;
  control::servo::ServoMode servo_mode = control::servo::ServoMode::Off;
  FaultCode fault = FaultCode::None;
  int fault_actuator = -1;
  double supply_pressure_pa = 0;
  std::uint32_t run_id = 0;
  std::int64_t run_index = 0;
  double max_internal_pressure_pa = 0;
  std::uint64_t ticks_with_commands = 0;
  FaultRecord fault_record;                     ///< the latched fault, whole (trip.code None: none)
  FaultRecord last_warning;                     ///< the last indicate-level crossing
  std::uint64_t warnings = 0;                   ///< warnings started so far
  SupplyStage supply_stage = SupplyStage::Off;  ///< measured, not asked for
  control::safety::Margins margins;             ///< how close each safety test came to tripping
  OpenLoopRecord open_loop;                     ///< the last open-loop valve offset
};

class StatusBoard {
 public:
  /// Holds a default StationStatus until the first publish().
  StatusBoard() noexcept;
  StatusBoard(const StatusBoard&) = delete;
  StatusBoard& operator=(const StatusBoard&) = delete;

  /// RT thread, the one writer: every field of `s` but ticks_with_commands (the station
  /// counts the commands it has done itself). \note real-time safe.
  void publish(const StationStatus& s) noexcept;
  /// Any thread: the fields as published (ticks_with_commands 0).
  [[nodiscard]] StationStatus load() const noexcept;

 private:
  std::atomic<std::uint64_t> tick_{0};
  std::atomic<double> time_{0};
  std::atomic<std::uint8_t> mode_{0};
  std::atomic<std::uint8_t> fault_{0};
  std::atomic<int> fault_actuator_{-1};
  std::atomic<double> supply_{0};
  std::atomic<std::uint32_t> run_id_{0};
  std::atomic<std::int64_t> run_index_{0};
  std::atomic<double> internal_{0};
  rt::SeqPublished<FaultRecord> record_;
  rt::SeqPublished<FaultRecord> warning_;
  std::atomic<std::uint64_t> warnings_{0};
  std::atomic<std::uint8_t> supply_stage_{0};
  rt::SeqPublished<control::safety::Margins> margins_;
  rt::SeqPublished<OpenLoopRecord> open_loop_;
};

}  // namespace shake::daemon
