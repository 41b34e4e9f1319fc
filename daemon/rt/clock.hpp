// Time source of the servo loop: a real monotonic clock, or a virtual one for simulation.
//
// The loop runs on an absolute grid t_k = t_0 + k * T; it asks the clock to sleep until t_k and
// measures the wake-up latency as now - t_k (cyclictest's definition). RealClock sleeps with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), so errors in one period never accumulate into
// the next. VirtualClock never sleeps: sleep_until_ns jumps time forward, so a simulated run goes
// as fast as the CPU allows and its wake-up latency is exactly 0. Both are real-time safe.
#pragma once

#include <atomic>
#include <cstdint>

namespace shake::daemon::rt {

class Clock {
 public:
  Clock() = default;
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;
  virtual ~Clock() = default;

  /// Monotonic time in nanoseconds. \note real-time safe.
  [[nodiscard]] virtual std::int64_t now_ns() noexcept = 0;
  /// Blocks until now_ns() >= t_ns; returns 0 or a positive errno. \note real-time safe.
  virtual int sleep_until_ns(std::int64_t t_ns) noexcept = 0;
};

/// CLOCK_MONOTONIC with absolute sleeps; an EINTR wake-up goes back to sleep.
class RealClock final : public Clock {
 public:
  [[nodiscard]] std::int64_t now_ns() noexcept override;
  int sleep_until_ns(std::int64_t t_ns) noexcept override;
};

/// Simulated time: advances only by sleep_until_ns (a jump) or advance_ns (e.g. a test that
/// stands for compute time). Readable from any thread.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(std::int64_t start_ns = 0) : now_(start_ns) {}

  [[nodiscard]] std::int64_t now_ns() noexcept override {
    return now_.load(std::memory_order_acquire);
  }
  int sleep_until_ns(std::int64_t t_ns) noexcept override {
    if (t_ns > now_.load(std::memory_order_relaxed)) now_.store(t_ns, std::memory_order_release);
    return 0;
  }
  /// Moves time forward by dt_ns (>= 0), as if the caller had computed for that long.
  void advance_ns(std::int64_t dt_ns) noexcept {
    now_.fetch_add(dt_ns > 0 ? dt_ns : 0, std::memory_order_acq_rel);
  }

 private:
  std::atomic<std::int64_t> now_;
};

}  // namespace shake::daemon::rt
