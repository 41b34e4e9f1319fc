// Process hardening for the servo loop (after LinuxCNC's uspace_rtapi_main): lock memory, stop
// glibc from returning or mmap-ing heap memory, prefault heap and stack, and hold the CPU out
// of deep idle states. Each step that needs a privilege reports a warning and goes on, or a
// refusal when realtime.require is set. Call before the RT thread starts (allocates, logs).
#pragma once

#include <cstddef>

#include "daemon/rt/rt_report.hpp"

namespace shake::daemon::rt {

struct HardeningOptions {
  bool require = false;                          ///< mlockall failing is a refusal
  std::size_t heap_prefault_bytes = 32U << 20U;  ///< touched once, kept by the heap
};

/// RLIMIT_MEMLOCK raised, mlockall(MCL_CURRENT|MCL_FUTURE), mallopt(M_TRIM_THRESHOLD, -1),
/// mallopt(M_MMAP_MAX, 0), heap prefault. Idempotent; process-wide.
RtReport harden_process(const HardeningOptions& options);

/// Touches kStackPrefaultBytes of the calling thread's stack so that the RT path never takes
/// a page fault on it. Call first thing on the RT thread. \note real-time safe.
inline constexpr std::size_t kStackPrefaultBytes = 256U << 10U;
void prefault_stack() noexcept;

/// Holds /dev/cpu_dma_latency at 0 us for its lifetime (the kernel's PM QoS request lasts as
/// long as the file stays open), which keeps CPUs out of deep C-states.
class DmaLatencyHold {
 public:
  /// Reports into `report`: granted, or a warning naming the errno (never a refusal: the loop
  /// runs without it, only with more wake-up latency from idle states).
  explicit DmaLatencyHold(RtReport& report);
  ~DmaLatencyHold();
  DmaLatencyHold(const DmaLatencyHold&) = delete;
  DmaLatencyHold& operator=(const DmaLatencyHold&) = delete;

  [[nodiscard]] bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace shake::daemon::rt
