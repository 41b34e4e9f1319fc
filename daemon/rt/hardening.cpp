#include "daemon/rt/hardening.hpp"

#include <fcntl.h>
#include <linux/capability.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "daemon/rt/capabilities.hpp"
#include "daemon/rt/errno_text.hpp"

namespace shake::daemon::rt {

namespace {

constexpr std::size_t kPageBytes = 4096;

// Keeps the compiler from dropping writes to memory it could prove dead.
inline void escape(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

void raise_memlock_limit(RtReport& report) {
  rlimit lim{};
  if (getrlimit(RLIMIT_MEMLOCK, &lim) != 0) return;
  if (lim.rlim_cur == RLIM_INFINITY) return;
  rlimit want{RLIM_INFINITY, RLIM_INFINITY};
  if (setrlimit(RLIMIT_MEMLOCK, &want) == 0) {
    report.granted.emplace_back("RLIMIT_MEMLOCK raised to unlimited");
    return;
  }
  // Not privileged: the soft limit can still go up to the hard one.
  want = {lim.rlim_max, lim.rlim_max};
  if (lim.rlim_max != lim.rlim_cur) setrlimit(RLIMIT_MEMLOCK, &want);
}

// CAP_IPC_LOCK lets mlockall ignore RLIMIT_MEMLOCK.
bool has_ipc_lock() {
  return has_capability(CAP_IPC_LOCK);
}

void lock_memory(RtReport& report, bool required) {
  // With a finite RLIMIT_MEMLOCK (and no CAP_IPC_LOCK), MCL_FUTURE turns every later mapping beyond
  // the limit (heap growth, the servo thread's stack) into an allocation failure: better not to
  // lock at all.
  rlimit lim{};
  if (getrlimit(RLIMIT_MEMLOCK, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && !has_ipc_lock()) {
    report.fail(required, "mlockall skipped: RLIMIT_MEMLOCK is " +
                              std::to_string(lim.rlim_cur >> 10U) +
                              " KiB, too small to lock all future memory (set "
                              "LimitMEMLOCK=infinity in the unit, or grant CAP_IPC_LOCK)");
    return;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.granted.emplace_back("mlockall(MCL_CURRENT|MCL_FUTURE)");
    return;
  }
  const int err = errno;
  report.fail(required, "mlockall(MCL_CURRENT|MCL_FUTURE) failed: " + errno_text(err) +
                            " (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)");
}

void tune_malloc(RtReport& report) {
  // mallopt returns 1 on success, 0 on error (not errno-style).
  if (mallopt(M_TRIM_THRESHOLD, -1) == 1 && mallopt(M_MMAP_MAX, 0) == 1) {
    report.granted.emplace_back("mallopt(M_TRIM_THRESHOLD, -1), mallopt(M_MMAP_MAX, 0)");
  } else {
    report.warnings.emplace_back("mallopt(M_TRIM_THRESHOLD / M_MMAP_MAX) rejected");
  }
}

void prefault_heap(RtReport& report, std::size_t bytes) {
  if (bytes == 0) return;
  auto* block = static_cast<unsigned char*>(std::malloc(bytes));
  if (block == nullptr) {
    report.warnings.push_back("heap prefault of " + std::to_string(bytes) + " bytes failed");
    return;
  }
  for (std::size_t i = 0; i < bytes; i += kPageBytes) block[i] = 1;
  escape(block);
  std::free(block);  // stays in the heap: trimming and mmap are off
  report.granted.push_back("heap prefaulted (" + std::to_string(bytes >> 20U) + " MiB)");
}

}  // namespace

RtReport harden_process(const HardeningOptions& options) {
  RtReport report;
  raise_memlock_limit(report);
  lock_memory(report, options.require);
  tune_malloc(report);
  prefault_heap(report, options.heap_prefault_bytes);
  return report;
}

void prefault_stack() noexcept {
  unsigned char area[kStackPrefaultBytes];
  for (std::size_t i = 0; i < kStackPrefaultBytes; i += kPageBytes) area[i] = 0;
  escape(area);  // the writes must reach the pages
}

DmaLatencyHold::DmaLatencyHold(RtReport& report) {
  fd_ = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    report.fail(false, "/dev/cpu_dma_latency: " + errno_text(err));
    return;
  }
  const std::int32_t zero_us = 0;
  if (write(fd_, &zero_us, sizeof zero_us) != static_cast<ssize_t>(sizeof zero_us)) {
    const int err = errno;
    close(fd_);
    fd_ = -1;
    report.fail(false, "writing 0 to /dev/cpu_dma_latency: " + errno_text(err));
    return;
  }
  report.granted.emplace_back("/dev/cpu_dma_latency held at 0 us");
}

DmaLatencyHold::~DmaLatencyHold() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace shake::daemon::rt
