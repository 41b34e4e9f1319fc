// CLOCK_MONOTONIC in nanoseconds, for the backends' I/O timing. \note real-time safe: the vDSO
// answers it without a system call.
#pragma once

#include <time.h>

#include <cstdint>

namespace shake::hal {

inline std::int64_t monotonic_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

}  // namespace shake::hal
