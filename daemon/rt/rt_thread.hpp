// The servo thread: SCHED_FIFO at the configured priority, set explicitly on this thread only
// (PTHREAD_EXPLICIT_SCHED, so the creator and every other thread stay SCHED_OTHER), pinned to
// the configured CPU, stack prefaulted before the body runs.
//
// Without the privilege (pthread_create returns EPERM: no CAP_SYS_NICE and RLIMIT_RTPRIO below
// the priority) the thread starts as SCHED_OTHER with a warning, unless `require` is set, in
// which case no thread starts and the report carries the refusal. An affinity the kernel
// rejects is handled the same way. pthread calls return a positive errno, never -1.
#pragma once

#include <pthread.h>

#include <atomic>
#include <functional>
#include <string>

#include "daemon/rt/rt_report.hpp"

namespace shake::daemon::rt {

struct RtThreadOptions {
  bool realtime = true;              ///< false: SCHED_OTHER on purpose (virtual-clock simulation)
  int priority = 80;                 ///< SCHED_FIFO priority (51..98 from the config)
  int cpu = -1;                      ///< CPU to pin to; -1: any
  bool require = false;              ///< refuse instead of falling back
  std::string name = "shake-servo";  ///< thread name (<= 15 characters shown)
};

class RtThread {
 public:
  RtThread() = default;
  ~RtThread() { join(); }
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;

  /// Starts `body` on the new thread. If the report is not ok() no thread was started.
  RtReport start(const RtThreadOptions& options, std::function<void()> body);
  /// Waits for the body to return (no-op if not started).
  void join();

  [[nodiscard]] bool started() const { return started_; }
  /// What the kernel granted, read back with pthread_getschedparam after creation.
  [[nodiscard]] int policy() const { return policy_; }
  [[nodiscard]] int priority() const { return priority_; }
  [[nodiscard]] bool pinned() const { return pinned_; }

 private:
  static void* trampoline(void* self);

  std::function<void()> body_;
  pthread_t thread_{};
  std::atomic<bool> started_{false};  // read by posting threads while join() writes it
  bool pinned_ = false;
  int policy_ = SCHED_OTHER;
  int priority_ = 0;
};

}  // namespace shake::daemon::rt
