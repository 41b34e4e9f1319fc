#include "daemon/rt/clock.hpp"

#include <cerrno>
#include <ctime>

namespace shake::daemon::rt {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;
}

std::int64_t RealClock::now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

int RealClock::sleep_until_ns(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  // clock_nanosleep returns the error number itself (never -1); with TIMER_ABSTIME a signal
  // interruption is simply retried against the same deadline.
  int rc = 0;
  do {
    rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  } while (rc == EINTR);
  return rc;
}

}  // namespace shake::daemon::rt
