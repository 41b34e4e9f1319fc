// hal::Backend: the boundary between the control software and the rig's I/O.
//
// Lifecycle (after ros2_control), and what each state means physically:
//   Unconfigured  nothing bound; read()/write() fail and touch no hardware.
//   Inactive      channels bound, sensors readable; write() holds every valve at null
//                 (whatever the frame says), so the actuators hold position on trapped oil.
//   Active        outputs live: write() sends the commanded valve openings.
//   Error         an I/O failure or an exception in the backend: read() and write() report
//                 Error, and write() still sends what it is given where the hardware allows.
//                 The backend decides nothing about the outputs: the station, told of the
//                 error, commands null and no pressure (one policy owner). configure() again
//                 is the way out.
//
//   Unconfigured --configure--> Inactive --activate--> Active --deactivate--> Inactive
//   any --(failure in read/write)--> Error --configure--> Inactive
//
// Threading: configure/activate/deactivate are NOT real-time safe (they allocate, open devices)
// and must not run concurrently with read()/write(). read()/write() are real-time safe: no
// allocation, no locks, no exceptions escape. set_supply_pressure_target() and state() are
// real-time safe and may be called from any thread (atomics). Exceptions stop here: the public
// methods catch them and turn them into an error message (and the Error state on the RT path).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "hal/frames.hpp"

namespace shake::hal {

enum class State { Unconfigured, Inactive, Active, Error };
enum class IoStatus { Ok, Error };

/// What one servo tick's I/O costs (read() + write()), as the backend measures it.
struct IoStats {
  std::uint64_t ticks = 0;  ///< completed read+write cycles
  double last_us = 0, avg_us = 0, max_us = 0;
  std::uint32_t ioctls_per_tick = 0;  ///< system calls into the driver in the last tick
};

/// What waiting for the hardware's next period found (Backend::wait_next_period).
struct PeriodWait {
  bool paced = false;         ///< false: this backend does not pace now (or the wait failed)
  bool failed = false;        ///< the wait failed: the backend latched Error (last_error says why)
  bool waited = false;        ///< blocked until the period began
  std::uint64_t skipped = 0;  ///< periods the hardware completed that were not taken (missed)
};

const char* state_name(State s);

class Backend {
 public:
  virtual ~Backend() = default;
  Backend() = default;
  Backend(const Backend&) = delete;
  Backend& operator=(const Backend&) = delete;

  /// Binds every channel for `rig`. Non-RT. From Unconfigured, Inactive or Error; success ->
  /// Inactive (nullopt), failure -> Unconfigured with the message (also in last_error()).
  std::optional<std::string> configure(const config::RigConfig& rig);
  /// Inactive -> Active: outputs go live. Non-RT.
  std::optional<std::string> activate();
  /// Active -> Inactive: valves to null. Non-RT.
  std::optional<std::string> deactivate();

  /// Supply-pressure set-point for the pump / unloading valve, Pa. RT-safe, any thread.
  void set_supply_pressure_target(double pa) {
    supply_target_pa_.store(pa, std::memory_order_relaxed);
  }
  [[nodiscard]] double supply_pressure_target() const {
    return supply_target_pa_.load(std::memory_order_relaxed);
  }

  /// RT-safe, any thread.
  [[nodiscard]] State state() const { return state_.load(std::memory_order_acquire); }
  /// Whether write() sends the caller's outputs (Active, and Error: the station decides
  /// there) rather than null (Inactive). RT-safe.
  [[nodiscard]] bool outputs_live() const {
    const State s = state();
    return s == State::Active || s == State::Error;
  }
  /// Actuator names in frame order, bound at configure. Non-RT (read it before activating).
  [[nodiscard]] const std::vector<std::string>& actuator_names() const { return names_; }
  /// The last failure, empty if none; an RT failure with the backend's detail (device,
  /// channel, driver's message) built here, off the servo thread. Non-RT.
  [[nodiscard]] std::string last_error() const;
  /// I/O time and ioctls per tick. RT-safe, any thread (relaxed atomics: each figure is
  /// consistent, the set may mix two ticks).
  [[nodiscard]] IoStats io_stats() const;

  /// Whether the hardware's own clock paces the servo loop (Comedi `pacing: daq`); the loop
  /// then waits in wait_next_period() instead of sleeping on the CPU's clock. Non-RT, after
  /// configure.
  [[nodiscard]] virtual bool paces() const { return false; }
  /// Blocks until the hardware's next period has begun (DAQ pacing: a complete scan is in the
  /// board's buffer, which the next read() takes), at most the backend's watchdog time; a
  /// stalled or overrun board latches Error. Not pacing: returns at once with
  /// `paced` false. RT-safe; only on the thread that calls read() and write().
  PeriodWait wait_next_period() noexcept;

  /// Samples every sensor into `frame`. RT-safe. Ok in Inactive and Active.
  IoStatus read(SensorFrame& frame) noexcept;
  /// Sends the valve commands (null unless Active or Error). RT-safe. The frame must carry
  /// exactly actuator_names().size() entries; otherwise the valves get null and Error is
  /// returned.
  IoStatus write(const CommandFrame& frame) noexcept;

 protected:
  // Implementations; they may throw (non-RT ones) and return false with last_error set.
  virtual std::optional<std::string> do_configure(const config::RigConfig& rig,
                                                  std::vector<std::string>& names) = 0;
  virtual void do_release() = 0;  ///< undo configure (close devices)
  virtual std::optional<std::string> do_activate() { return std::nullopt; }
  /// Valves to null now (deactivate, release). Must not throw.
  virtual void do_hold_null() noexcept = 0;
  virtual IoStatus do_read(SensorFrame& frame) = 0;
  /// Only a backend whose paces() is true; `failed` latches Error with last_error's detail.
  virtual PeriodWait do_wait_next_period() { return {}; }
  /// `valve` has names().size() entries; null already applied unless Active.
  virtual IoStatus do_write(const std::array<double, kMaxActuators>& valve, int count) = 0;

  /// RT path: latch Error with a message (fixed buffer, no allocation).
  void fail_rt(const char* message) noexcept;
  /// Details of the RT failure latched last (built off the servo thread), empty if none.
  [[nodiscard]] virtual std::string describe_rt_failure() const { return {}; }
  /// The RT path counts each call into the driver here.
  void count_ioctls(std::uint32_t n) noexcept { tick_ioctls_ += n; }

 private:
  std::atomic<State> state_{State::Unconfigured};
  std::atomic<double> supply_target_pa_{0.0};
  std::vector<std::string> names_;
  std::string error_;
  std::array<char, 256> rt_error_{};
  std::atomic<bool> rt_error_set_{false};
  std::array<double, kMaxActuators> null_valves_{};
  // I/O accounting: the tick's figures on the servo thread, published at the end of write().
  void publish_io(std::int64_t write_ns) noexcept;
  std::int64_t tick_read_ns_ = 0;
  std::uint32_t tick_ioctls_ = 0;
  std::atomic<std::uint64_t> io_ticks_{0};
  std::atomic<std::int64_t> io_last_ns_{0}, io_max_ns_{0}, io_sum_ns_{0};
  std::atomic<std::uint32_t> io_ioctls_{0};
};

}  // namespace shake::hal
