// Real-time preflight (`shaketabled --config FILE --preflight`): whether this machine can run
// the servo loop on time, check by check, each with what was found and the fix. The kernel,
// CPU, governor and interrupt checks read /sys and /proc under `SystemFiles::root` (a test
// gives a tree of its own); the limits come from the process (getrlimit, capget).
#pragma once

#include <sys/resource.h>

#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "daemon/rt/rt_report.hpp"

namespace shake::daemon::rt {

enum class CheckLevel { Ok, NotApplicable, Warning, Refusal };
const char* level_name(CheckLevel level);

struct PreflightCheck {
  std::string name;  ///< e.g. "kernel"
  CheckLevel level = CheckLevel::Ok;
  std::string finding;  ///< what was found
  std::string fix;      ///< empty when nothing is to be done
};

struct PreflightInputs {
  int cpu = -1;           ///< realtime.cpu (-1: not pinned)
  int priority = 80;      ///< realtime.priority
  bool require = false;   ///< realtime.require: a failed requirement is a refusal
  double fs_hz = 1000.0;  ///< rig.fs_hz
  /// The Comedi devices the rig uses (/dev/comediN); empty for the simulated backend.
  std::vector<std::string> comedi_devices;
};

/// The Comedi devices the rig uses, each once (none for the simulated backend).
std::vector<std::string> comedi_devices(const config::RigConfig& rig);
/// The rig's realtime section, rate and Comedi devices.
PreflightInputs preflight_inputs(const config::RigConfig& rig);

/// Where /sys and /proc are read from: "" is this machine.
struct SystemFiles {
  std::string root;
  [[nodiscard]] std::optional<std::string> read(const std::string& path) const;
  [[nodiscard]] std::optional<std::string> link_name(const std::string& path) const;
  [[nodiscard]] std::vector<std::string> entries(const std::string& dir) const;
};

struct ProcessLimits {
  rlim_t memlock = 0;  ///< RLIMIT_MEMLOCK soft limit (RLIM_INFINITY: none)
  rlim_t rtprio = 0;   ///< RLIMIT_RTPRIO soft limit
  bool cap_ipc_lock = false;
  bool cap_sys_nice = false;
  static ProcessLimits of_this_process();
};

/// Memory a locked servo process needs at least (its heap prefault, stacks and code).
inline constexpr rlim_t kMinLockedBytes = 256ULL << 20U;

/// PREEMPT_RT (/sys/kernel/realtime reads 1). A refusal when `require`, else a warning.
PreflightCheck kernel_check(const PreflightInputs& in, const SystemFiles& sys);
/// The servo CPU: pinned, online, isolated (isolcpus or nohz_full).
PreflightCheck cpu_check(const PreflightInputs& in, const SystemFiles& sys);
/// The servo CPU's frequency governor (performance), or none (a fixed clock, a VM).
PreflightCheck governor_check(const PreflightInputs& in, const SystemFiles& sys);
/// Each Comedi device's interrupt: its thread's SCHED_FIFO priority above the servo thread's
/// (it wakes the servo thread under PREEMPT_RT) and its affinity on the servo CPU.
std::vector<PreflightCheck> interrupt_checks(const PreflightInputs& in, const SystemFiles& sys);
/// Memory lock and real-time priority limits.
PreflightCheck memlock_check(const PreflightInputs& in, const ProcessLimits& limits);
PreflightCheck rtprio_check(const PreflightInputs& in, const ProcessLimits& limits);

/// At start on the real clock: the kernel, CPU, interrupt and governor checks into `report`
/// (a refusal only where `in.require` makes one: the kernel; the limits are hardening's own).
void startup_checks(const PreflightInputs& in, const SystemFiles& sys, RtReport& report);

/// All of the above, in the order printed.
std::vector<PreflightCheck> static_checks(const PreflightInputs& in, const SystemFiles& sys,
                                          const ProcessLimits& limits);

/// The wake-up lateness of a thread sleeping to absolute deadlines at fs_hz on the servo CPU.
struct LatencyMeasure {
  long samples = 0;
  double max_us = 0;
  double p99_us = 0;
  bool fifo = false;  ///< SCHED_FIFO at the servo priority was granted
  bool pinned = false;
  std::string error;  ///< the thread could not run at all
};
LatencyMeasure measure_latency(const PreflightInputs& in, double seconds);
/// Ok under 10 % of the period at its maximum, a warning under 50 %, else a refusal (the loop
/// would miss its deadlines); `seconds` is what was measured.
PreflightCheck latency_check(const PreflightInputs& in, const LatencyMeasure& m, double seconds);

/// The report: a line per check with its level, the fix indented below, and a last line that
/// counts the refusals and warnings.
std::string format_preflight(const std::vector<PreflightCheck>& checks);
[[nodiscard]] bool any_refusal(const std::vector<PreflightCheck>& checks);

}  // namespace shake::daemon::rt
