#include <time.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "daemon/rt/preflight.hpp"
#include "daemon/rt/rt_thread.hpp"

namespace shake::daemon::rt {

namespace {

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  return {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace

LatencyMeasure measure_latency(const PreflightInputs& in, double seconds) {
  LatencyMeasure m;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / in.fs_hz));
  const auto periods = static_cast<std::size_t>(std::max(1.0, std::round(seconds * in.fs_hz)));
  std::vector<std::int64_t> late(periods, 0);  // allocated here, not on the measuring thread
  RtThread thread;
  RtThreadOptions options;
  options.priority = in.priority;
  options.cpu = in.cpu;
  options.name = "shake-preflight";
  const RtReport report = thread.start(options, [&] {
    std::int64_t next = now_ns() + period_ns;
    for (std::size_t i = 0; i < periods; ++i, next += period_ns) {
      const timespec at = to_timespec(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
      }
      late[i] = now_ns() - next;
    }
  });
  if (!report.ok()) {
    m.error = report.refusal;
    return m;
  }
  thread.join();
  m.fifo = thread.policy() == SCHED_FIFO;
  m.pinned = thread.pinned();
  m.samples = static_cast<long>(periods);
  std::sort(late.begin(), late.end());
  m.max_us = static_cast<double>(late.back()) / 1e3;
  m.p99_us = static_cast<double>(late[std::min(periods - 1, periods * 99 / 100)]) / 1e3;
  return m;
}

PreflightCheck latency_check(const PreflightInputs& in, const LatencyMeasure& m, double seconds) {
  PreflightCheck c{"latency", CheckLevel::Ok, "", ""};
  if (!m.error.empty()) {
    c.level = CheckLevel::Refusal;
    c.finding = "the measuring thread did not run: " + m.error;
    return c;
  }
  const double period_us = 1e6 / in.fs_hz;
  char text[256];
  std::snprintf(text, sizeof text,
                "wake-up lateness over %.1f s at %.0f Hz (%s, %s): max %.0f us, p99 %.0f us, "
                "max %.0f %% of the %.0f us period",
                seconds, in.fs_hz, m.fifo ? "SCHED_FIFO" : "SCHED_OTHER: no privilege",
                m.pinned ? ("CPU " + std::to_string(in.cpu)).c_str() : "not pinned", m.max_us,
                m.p99_us, 100.0 * m.max_us / period_us, period_us);
  c.finding = text;
  if (m.max_us < 0.1 * period_us) return c;
  c.level = m.max_us < 0.5 * period_us ? CheckLevel::Warning : CheckLevel::Refusal;
  c.fix =
      "an isolated CPU on a PREEMPT_RT kernel; then cyclictest and hwlatdetect (SMIs, BIOS "
      "power settings) for what remains";
  return c;
}

}  // namespace shake::daemon::rt
