#include "daemon/rt/rt_thread.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "daemon/rt/errno_text.hpp"
#include "daemon/rt/hardening.hpp"

namespace shake::daemon::rt {

namespace {

// One attempt at pthread_create with the requested policy and affinity; returns its errno.
int create(pthread_t& thread, bool fifo, int priority, int cpu, void* (*entry)(void*), void* arg) {
  pthread_attr_t attr;
  int rc = pthread_attr_init(&attr);
  if (rc != 0) return rc;
  sched_param param{};
  param.sched_priority = fifo ? priority : 0;
  rc = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  if (rc == 0) rc = pthread_attr_setschedpolicy(&attr, fifo ? SCHED_FIFO : SCHED_OTHER);
  if (rc == 0) rc = pthread_attr_setschedparam(&attr, &param);
  if (rc == 0 && cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(cpu), &set);
    rc = pthread_attr_setaffinity_np(&attr, sizeof set, &set);
  }
  if (rc == 0) rc = pthread_create(&thread, &attr, entry, arg);
  pthread_attr_destroy(&attr);
  return rc;
}

}  // namespace

RtReport RtThread::start(const RtThreadOptions& options, std::function<void()> body) {
  RtReport report;
  if (started_) {
    report.refusal = "servo thread already started";
    return report;
  }
  body_ = std::move(body);
  bool fifo = options.realtime;
  int cpu = options.cpu < 0 || options.cpu >= CPU_SETSIZE ? -1 : options.cpu;
  if (options.cpu >= CPU_SETSIZE) {
    report.fail(options.require, "CPU " + std::to_string(options.cpu) + " is out of range");
  }
  for (;;) {
    const int rc = create(thread_, fifo, options.priority, cpu, &RtThread::trampoline, this);
    if (rc == 0) break;
    if (fifo && rc == EPERM) {
      report.fail(options.require,
                  "SCHED_FIFO priority " + std::to_string(options.priority) +
                      " refused: " + errno_text(rc) + " (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= " +
                      std::to_string(options.priority) + ", e.g. LimitRTPRIO= in the unit)");
      if (!report.ok()) return report;
      fifo = false;
      continue;
    }
    if (cpu >= 0 && (rc == EINVAL || rc == EPERM)) {
      report.fail(options.require,
                  "CPU affinity to CPU " + std::to_string(cpu) + " refused: " + errno_text(rc));
      if (!report.ok()) return report;
      cpu = -1;
      continue;
    }
    report.refusal = "cannot create the servo thread: " + errno_text(rc);
    return report;
  }
  started_ = true;
  pinned_ = cpu >= 0;
  pthread_setname_np(thread_, options.name.substr(0, 15).c_str());

  // With PTHREAD_EXPLICIT_SCHED glibc applies the policy before the thread runs and fails the
  // create otherwise, so success means granted. (Reading it back with pthread_getschedparam
  // fails with ESRCH once a short body has already returned.)
  policy_ = fifo ? SCHED_FIFO : SCHED_OTHER;
  priority_ = fifo ? options.priority : 0;
  if (policy_ == SCHED_FIFO) {
    report.granted.push_back("servo thread SCHED_FIFO priority " + std::to_string(priority_));
  }
  if (pinned_) report.granted.push_back("servo thread pinned to CPU " + std::to_string(cpu));
  return report;
}

void RtThread::join() {
  if (!started_) return;
  pthread_join(thread_, nullptr);
  started_ = false;
}

void* RtThread::trampoline(void* self) {
  prefault_stack();
  static_cast<RtThread*>(self)->body_();
  return nullptr;
}

}  // namespace shake::daemon::rt
