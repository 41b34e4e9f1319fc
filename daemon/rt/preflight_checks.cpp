#include <dirent.h>
#include <linux/capability.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "daemon/rt/capabilities.hpp"
#include "daemon/rt/preflight.hpp"

namespace shake::daemon::rt {

namespace {

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i])) != 0) ++i;
  return s.substr(i);
}

/// A kernel CPU list ("0-3,6,8-9") holds `cpu`.
bool list_holds(const std::string& list, int cpu) {
  std::stringstream in(trimmed(list));
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto dash = part.find('-');
    try {
      const int lo = std::stoi(part.substr(0, dash));
      const int hi = dash == std::string::npos ? lo : std::stoi(part.substr(dash + 1));
      if (cpu >= lo && cpu <= hi) return true;
    } catch (const std::exception&) {
      return false;
    }
  }
  return false;
}

PreflightCheck check(const char* name, CheckLevel level, std::string finding,
                     std::string fix = "") {
  return {name, level, std::move(finding), std::move(fix)};
}

CheckLevel failed(bool require) {
  return require ? CheckLevel::Refusal : CheckLevel::Warning;
}

std::string kernel_release(const SystemFiles& sys) {
  if (auto r = sys.read("/proc/sys/kernel/osrelease")) return trimmed(*r);
  return "unknown release";
}

std::string cpu_path(int cpu, const char* leaf) {
  return "/sys/devices/system/cpu/cpu" + std::to_string(cpu) + "/" + leaf;
}

/// The servo thread's CPU, or CPU 0 for the machine-wide checks of an unpinned thread.
int servo_cpu(const PreflightInputs& in) {
  return in.cpu >= 0 ? in.cpu : 0;
}

/// The threaded handler of IRQ `irq` ("irq/NN-name"): its PID, or empty.
std::optional<std::string> irq_thread(const SystemFiles& sys, int irq) {
  const std::string prefix = "irq/" + std::to_string(irq) + "-";
  for (const auto& pid : sys.entries("/proc")) {
    if (pid.empty() ||
        !std::all_of(pid.begin(), pid.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    const auto comm = sys.read("/proc/" + pid + "/comm");
    if (comm && trimmed(*comm).rfind(prefix, 0) == 0) return pid;
  }
  return std::nullopt;
}

/// /proc/PID/stat fields 40 (rt_priority) and 41 (policy), counted after the command's ')'.
bool thread_sched(const SystemFiles& sys, const std::string& pid, int& priority, int& policy) {
  const auto stat = sys.read("/proc/" + pid + "/stat");
  if (!stat) return false;
  const auto close = stat->rfind(')');
  if (close == std::string::npos) return false;
  std::stringstream in(stat->substr(close + 1));
  std::vector<std::string> fields;  // fields[0] is field 3 (state)
  for (std::string f; in >> f;) fields.push_back(f);
  if (fields.size() < 39) return false;
  try {
    priority = std::stoi(fields[37]);
    policy = std::stoi(fields[38]);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace

const char* level_name(CheckLevel level) {
  switch (level) {
    case CheckLevel::Ok:
      return "ok";
    case CheckLevel::NotApplicable:
      return "n/a";
    case CheckLevel::Warning:
      return "warning";
    case CheckLevel::Refusal:
      return "refusal";
  }
  return "?";
}

std::optional<std::string> SystemFiles::read(const std::string& path) const {
  std::ifstream in(root + path);
  if (!in) return std::nullopt;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<std::string> SystemFiles::link_name(const std::string& path) const {
  char target[4096];
  const ssize_t n = readlink((root + path).c_str(), target, sizeof target - 1);
  if (n <= 0) return std::nullopt;
  const std::string t(target, static_cast<std::size_t>(n));
  return t.substr(t.rfind('/') + 1);
}

std::vector<std::string> SystemFiles::entries(const std::string& dir) const {
  std::vector<std::string> names;
  DIR* d = opendir((root + dir).c_str());
  if (d == nullptr) return names;
  while (const dirent* e = readdir(d)) names.emplace_back(e->d_name);
  closedir(d);
  return names;
}

ProcessLimits ProcessLimits::of_this_process() {
  ProcessLimits l;
  rlimit r{};
  if (getrlimit(RLIMIT_MEMLOCK, &r) == 0) l.memlock = r.rlim_cur;
  if (getrlimit(RLIMIT_RTPRIO, &r) == 0) l.rtprio = r.rlim_cur;
  l.cap_ipc_lock = has_capability(CAP_IPC_LOCK);
  l.cap_sys_nice = has_capability(CAP_SYS_NICE);
  return l;
}

PreflightCheck kernel_check(const PreflightInputs& in, const SystemFiles& sys) {
  const auto flag = sys.read("/sys/kernel/realtime");
  const std::string release = kernel_release(sys);
  if (flag && trimmed(*flag) == "1")
    return check("kernel", CheckLevel::Ok, "PREEMPT_RT (" + release + ")");
  return check("kernel", failed(in.require),
               "not a PREEMPT_RT kernel (" + release + ": /sys/kernel/realtime " +
                   (flag ? "reads " + trimmed(*flag) : std::string("is absent")) +
                   "): interrupts and kernel code can hold the servo thread off for milliseconds",
               "boot a PREEMPT_RT kernel (Debian: apt-get install linux-image-rt-amd64)");
}

PreflightCheck cpu_check(const PreflightInputs& in, const SystemFiles& sys) {
  if (in.cpu < 0) {
    return check("servo CPU", CheckLevel::Warning,
                 "not pinned (realtime.cpu: -1): the servo thread shares every CPU with the rest",
                 "set realtime.cpu to a CPU isolated for it");
  }
  const auto online = sys.read("/sys/devices/system/cpu/online");
  if (online && !list_holds(*online, in.cpu)) {
    return check(
        "servo CPU", CheckLevel::Refusal,
        "CPU " + std::to_string(in.cpu) + " is not online (online: " + trimmed(*online) + ")",
        "set realtime.cpu to an online CPU");
  }
  const auto isolated = sys.read("/sys/devices/system/cpu/isolated");
  const auto nohz = sys.read("/sys/devices/system/cpu/nohz_full");
  const bool is_isolated = isolated && list_holds(*isolated, in.cpu);
  const bool is_nohz = nohz && list_holds(*nohz, in.cpu);
  const std::string cpu = "CPU " + std::to_string(in.cpu);
  if (is_isolated) {
    return check("servo CPU", CheckLevel::Ok,
                 cpu + " isolated (isolcpus" + (is_nohz ? ", nohz_full" : "") + ")");
  }
  return check("servo CPU", CheckLevel::Warning,
               cpu + " is not isolated (isolated: " +
                   (isolated && !trimmed(*isolated).empty() ? trimmed(*isolated) : "none") +
                   (is_nohz ? "; nohz_full only" : "") +
                   "): other threads and interrupts run on it",
               "add isolcpus=" + std::to_string(in.cpu) + " nohz_full=" + std::to_string(in.cpu) +
                   " rcu_nocbs=" + std::to_string(in.cpu) +
                   " to the kernel command line, or give the daemon a cpuset of its own");
}

PreflightCheck governor_check(const PreflightInputs& in, const SystemFiles& sys) {
  const int cpu = servo_cpu(in);
  const auto governor = sys.read(cpu_path(cpu, "cpufreq/scaling_governor"));
  const std::string name = "CPU " + std::to_string(cpu) + " governor";
  if (!governor) {
    return check(
        "CPU frequency", CheckLevel::NotApplicable,
        "no cpufreq on CPU " + std::to_string(cpu) + " (a fixed clock or a virtual machine)");
  }
  const std::string g = trimmed(*governor);
  if (g == "performance") return check("CPU frequency", CheckLevel::Ok, name + ": performance");
  return check(
      "CPU frequency", CheckLevel::Warning,
      name + ": " + g + " (the clock changes under the loop: wake-ups take longer at a low one)",
      "cpupower frequency-set -g performance (or cpufreq.default_governor=performance on "
      "the kernel command line)");
}

std::vector<PreflightCheck> interrupt_checks(const PreflightInputs& in, const SystemFiles& sys) {
  std::vector<PreflightCheck> out;
  if (in.comedi_devices.empty()) {
    out.push_back(check("DAQ interrupt", CheckLevel::NotApplicable, "simulated backend: no board"));
    return out;
  }
  for (const auto& device : in.comedi_devices) {
    const std::string minor = device.substr(device.rfind('/') + 1);  // comedi0
    const std::string dev = "/sys/class/comedi/" + minor + "/device";
    const std::string what =
        device + " (" + sys.link_name(dev + "/driver").value_or("no driver") + ")";
    const auto irq_text = sys.read(dev + "/irq");
    int irq = 0;
    try {
      irq = irq_text ? std::stoi(*irq_text) : 0;
    } catch (const std::exception&) {
      irq = 0;
    }
    if (irq <= 0) {
      out.push_back(check("DAQ interrupt", CheckLevel::NotApplicable,
                          what + ": no interrupt line in sysfs (not present here, or polled)"));
      continue;
    }
    const std::string name = what + " IRQ " + std::to_string(irq);
    const auto affinity = sys.read("/proc/irq/" + std::to_string(irq) + "/smp_affinity_list");
    std::string finding, fix;
    CheckLevel level = CheckLevel::Ok;
    const auto pid = irq_thread(sys, irq);
    int priority = 0, policy = 0;
    if (!pid) {
      finding = name + ": not threaded (runs as a hard interrupt, above every thread)";
    } else if (!thread_sched(sys, *pid, priority, policy)) {
      level = CheckLevel::Warning;
      finding = name + ": thread " + *pid + " whose scheduling could not be read";
    } else {
      finding = name + ": thread " + *pid + " SCHED_" + (policy == 1 ? "FIFO" : "OTHER") + " " +
                std::to_string(priority);
      if (policy != 1 || priority <= in.priority) {
        level = CheckLevel::Warning;
        finding += ", not above the servo thread's " + std::to_string(in.priority) +
                   " (the board's interrupt wakes the servo thread)";
        fix = "chrt -f -p " + std::to_string(std::min(99, in.priority + 5)) + " " + *pid;
      }
    }
    if (affinity && in.cpu >= 0 && !list_holds(*affinity, in.cpu)) {
      level = CheckLevel::Warning;
      finding += "; affinity " + trimmed(*affinity) + " leaves out the servo CPU " +
                 std::to_string(in.cpu);
      fix += std::string(fix.empty() ? "" : "; ") + "echo " + std::to_string(in.cpu) +
             " > /proc/irq/" + std::to_string(irq) + "/smp_affinity_list";
    }
    out.push_back(check("DAQ interrupt", level, finding, fix));
  }
  return out;
}

PreflightCheck memlock_check(const PreflightInputs& in, const ProcessLimits& limits) {
  if (limits.cap_ipc_lock || limits.memlock == RLIM_INFINITY) {
    return check("memory lock", CheckLevel::Ok,
                 limits.cap_ipc_lock ? "CAP_IPC_LOCK" : "RLIMIT_MEMLOCK unlimited");
  }
  const std::string mib = std::to_string(limits.memlock >> 20U) + " MiB";
  if (limits.memlock >= kMinLockedBytes) {
    return check("memory lock", CheckLevel::Ok, "RLIMIT_MEMLOCK " + mib);
  }
  return check("memory lock", failed(in.require),
               "RLIMIT_MEMLOCK " + mib +
                   " without CAP_IPC_LOCK: mlockall fails, and the servo "
                   "path can take page faults",
               "LimitMEMLOCK=infinity in the unit (the shipped unit sets it), or CAP_IPC_LOCK");
}

PreflightCheck rtprio_check(const PreflightInputs& in, const ProcessLimits& limits) {
  if (limits.cap_sys_nice) return check("RT priority", CheckLevel::Ok, "CAP_SYS_NICE");
  if (limits.rtprio == RLIM_INFINITY || limits.rtprio >= static_cast<rlim_t>(in.priority)) {
    return check(
        "RT priority", CheckLevel::Ok,
        "RLIMIT_RTPRIO " + (limits.rtprio == RLIM_INFINITY ? std::string("unlimited")
                                                           : std::to_string(limits.rtprio)));
  }
  return check("RT priority", failed(in.require),
               "RLIMIT_RTPRIO " + std::to_string(limits.rtprio) + " below realtime.priority " +
                   std::to_string(in.priority) +
                   " without CAP_SYS_NICE: the servo thread runs "
                   "SCHED_OTHER",
               "LimitRTPRIO=" + std::to_string(in.priority) +
                   " in the unit (the shipped unit sets it), or CAP_SYS_NICE");
}

std::vector<PreflightCheck> static_checks(const PreflightInputs& in, const SystemFiles& sys,
                                          const ProcessLimits& limits) {
  std::vector<PreflightCheck> out{kernel_check(in, sys), cpu_check(in, sys),
                                  memlock_check(in, limits), rtprio_check(in, limits)};
  for (auto& c : interrupt_checks(in, sys)) out.push_back(std::move(c));
  out.push_back(governor_check(in, sys));
  return out;
}

}  // namespace shake::daemon::rt
