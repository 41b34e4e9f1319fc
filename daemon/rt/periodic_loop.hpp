// The periodic runner of the servo loop, generic over its tick body.
//
// Grid: t_k = t_0 + k T with T = 1 / fs; the loop sleeps until t_k on an absolute clock, so
// jitter never accumulates. Per tick: wake-up latency L_k = now - t_k (cyclictest's measure),
// then the body (read all inputs -> control law -> write all outputs -> push a sample record),
// then compute time C_k = end - wake. A tick that ends after t_{k+1} has made that deadline
// unreachable: like cyclictest (`while (now > next) next += period`) the loop skips every grid
// point already in the past, counts each as a missed period and stays on the original grid.
// max_consecutive_misses missed periods with no on-time tick in between latch the fault flag;
// the loop keeps running so that the body (which sees TickInfo::faulted) can hold the valves
// safe, and `reset` clears the flag (RigSession::reset) once the valves are at null.
//
// Paced by hardware (a Pacer: the DAQ board's scan clock, `pacing: daq`), the loop waits on
// the pacer instead of the clock, and the grid is the hardware's: a tick whose wait blocked
// was scheduled at its wake (the period began during the wait); one whose period had already
// begun (the tick before ran late) was scheduled one period after the last, and its wake-up
// latency is that lateness. Missed periods are the ones the pacer reports skipped (scans older
// than the one taken), not the CPU clock's. When the pacer does not pace (the hardware is being
// reconfigured, or failed) the loop falls back to the clock for that period.
//
// Nothing here allocates, locks or throws; the body must be noexcept. Log through the optional
// event ring, never from the RT thread itself.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "config/rig_config.hpp"
#include "daemon/rt/clock.hpp"
#include "daemon/rt/latency_stats.hpp"
#include "daemon/rt/pacer.hpp"
#include "daemon/rt/spsc_ring.hpp"

namespace shake::daemon::rt {

/// What the body knows about the tick it runs.
struct TickInfo {
  std::uint64_t tick = 0;          ///< ticks executed before this one
  std::uint64_t period_index = 0;  ///< grid index k (skipped periods included): t = k T
  std::int64_t scheduled_ns = 0;   ///< t_k
  std::int64_t wake_ns = 0;        ///< when the loop woke for it
  bool faulted = false;            ///< the consecutive-miss fault is latched
};

enum class LoopEventKind : std::uint8_t {
  DeadlineMissed,  ///< value = periods skipped after the tick
  MissFault,       ///< value = consecutive missed periods that latched the fault
  ClockError,      ///< value = errno returned by the clock's sleep
};
struct LoopEvent {
  LoopEventKind kind = LoopEventKind::DeadlineMissed;
  std::uint64_t period_index = 0;
  std::int64_t value = 0;
};
/// RT thread -> supervisor: what a non-RT thread should log.
using LoopEventRing = SpscRing<LoopEvent, 256>;

struct LoopTiming {
  std::int64_t period_ns = 1'000'000;
  std::uint64_t max_consecutive_misses = 5;
};

/// Period from the rig's fs_hz, miss limit from its realtime section.
inline LoopTiming loop_timing(const config::RigConfig& rig) {
  return {static_cast<std::int64_t>(std::llround(1e9 / rig.fs_hz)),
          static_cast<std::uint64_t>(rig.realtime.max_consecutive_misses)};
}

template <class Tick>
class PeriodicLoop {
  static_assert(std::is_nothrow_invocable_v<Tick&, const TickInfo&>,
                "the tick body must be callable as body(const TickInfo&) noexcept");

 public:
  PeriodicLoop(Clock& clock, LoopTiming timing, Tick& tick, LatencyStats& stats,
               LoopEventRing* events = nullptr, Pacer* pacer = nullptr) noexcept
      : clock_(clock),
        timing_(timing),
        tick_(tick),
        stats_(stats),
        events_(events),
        pacer_(pacer) {}

  /// Runs on the calling thread until request_stop() or `max_ticks` executed ticks (0: no
  /// limit). The grid starts one period after the call. \note real-time safe.
  void run(std::uint64_t max_ticks = 0) noexcept {
    const std::int64_t period = timing_.period_ns;
    std::int64_t next = clock_.now_ns() + period;
    std::uint64_t k = 0;
    for (std::uint64_t executed = 0; max_ticks == 0 || executed < max_ticks; ++executed) {
      if (stop_.load(std::memory_order_acquire)) break;
      const Pace pace = pacer_ != nullptr ? pacer_->wait_next_period() : Pace{};
      std::uint64_t missed = 0;
      if (pace.paced) {
        missed = pace.skipped;
        next += static_cast<std::int64_t>(missed) * period;
        k += missed;
      } else {
        const int rc = clock_.sleep_until_ns(next);
        if (rc != 0) emit(LoopEventKind::ClockError, k, rc);
      }
      const std::int64_t wake = clock_.now_ns();
      // Paced: the hardware's period began at the wake if the wait blocked, else no later.
      const std::int64_t scheduled =
          pace.paced ? (pace.waited ? wake : std::min(next, wake)) : next;
      tick_(TickInfo{ticks_done_, k, scheduled, wake, fault_.load(std::memory_order_relaxed)});
      const std::int64_t done = clock_.now_ns();

      next = scheduled + period;
      ++k;
      // cyclictest's skip on the clock: stay on the grid, count what was lost. Paced, the
      // hardware counts it (the next wait's skipped periods).
      while (!pace.paced && done > next) {
        next += period;
        ++k;
        ++missed;
      }
      const std::uint64_t run_of_misses = stats_.record_tick(wake - scheduled, done - wake, missed);
      ticks_done_ += 1;
      progress_.store(ticks_done_, std::memory_order_release);
      if (missed > 0) emit(LoopEventKind::DeadlineMissed, k, static_cast<std::int64_t>(missed));
      if (run_of_misses >= timing_.max_consecutive_misses &&
          !fault_.load(std::memory_order_relaxed)) {
        fault_.store(true, std::memory_order_release);
        emit(LoopEventKind::MissFault, k, static_cast<std::int64_t>(run_of_misses));
      }
    }
  }

  /// Any thread: the loop returns before its next tick. \note real-time safe.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  /// Any thread: true once max_consecutive_misses missed periods came in a row.
  [[nodiscard]] bool faulted() const noexcept { return fault_.load(std::memory_order_acquire); }
  /// Supervisor, after it has made the rig safe again.
  void clear_fault() noexcept { fault_.store(false, std::memory_order_release); }
  /// Any thread: ticks executed so far (the watchdog's progress counter).
  [[nodiscard]] std::uint64_t progress() const noexcept {
    return progress_.load(std::memory_order_acquire);
  }

 private:
  void emit(LoopEventKind kind, std::uint64_t k, std::int64_t value) noexcept {
    if (events_ != nullptr) events_->push(LoopEvent{kind, k, value});
  }

  Clock& clock_;
  LoopTiming timing_;
  Tick& tick_;
  LatencyStats& stats_;
  LoopEventRing* events_;
  Pacer* pacer_;
  std::uint64_t ticks_done_ = 0;  // RT thread only
  std::atomic<std::uint64_t> progress_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> fault_{false};
};

}  // namespace shake::daemon::rt
