// The real-time preflight's checks on /sys and /proc trees made by the test (a PREEMPT_RT
// machine, this kind of VM, a board's interrupt thread at the wrong priority), its grading of
// a latency measurement, a short measurement on this machine, and the start-up refusal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/rt/preflight.hpp"
#include "daemon/rt/rt_runner.hpp"

namespace shake::daemon::rt::preflight_test {
namespace {

namespace fs = std::filesystem;

/// A tree of /sys and /proc files under a temporary root.
class Tree {
 public:
  explicit Tree(const std::string& name)
      : root_(fs::temp_directory_path() /
              ("shake-preflight-" + name + "-" + std::to_string(getpid()))) {
    fs::remove_all(root_);
    fs::create_directories(root_);
    write("/proc/sys/kernel/osrelease", "6.1.0-test-amd64\n");
  }
  ~Tree() { fs::remove_all(root_); }
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;

  void write(const std::string& path, const std::string& text) const {
    const fs::path p = root_ / path.substr(1);
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  void link(const std::string& path, const std::string& target) const {
    const fs::path p = root_ / path.substr(1);
    fs::create_directories(p.parent_path());
    fs::create_symlink(target, p);
  }
  /// An interrupt thread as /proc shows it: comm, and stat with rt_priority and policy.
  void irq_thread(int pid, const std::string& comm, int priority, int policy) const {
    write("/proc/" + std::to_string(pid) + "/comm", comm + "\n");
    std::string stat = std::to_string(pid) + " (" + comm + ") S";
    for (int field = 4; field <= 39; ++field) stat += " 0";
    stat += " " + std::to_string(priority) + " " + std::to_string(policy) + " 0 0 0\n";
    write("/proc/" + std::to_string(pid) + "/stat", stat);
  }
  [[nodiscard]] SystemFiles files() const { return SystemFiles{root_.string()}; }

 private:
  fs::path root_;
};

PreflightInputs pinned_to(int cpu) {
  PreflightInputs in;
  in.cpu = cpu;
  return in;
}

TEST(Preflight, AKernelWithoutPreemptRtIsAWarningOrWithRequireARefusal) {
  Tree tree("kernel");
  PreflightInputs in;
  auto c = kernel_check(in, tree.files());
  EXPECT_EQ(c.level, CheckLevel::Warning);
  EXPECT_NE(c.finding.find("not a PREEMPT_RT kernel (6.1.0-test-amd64: /sys/kernel/realtime is "
                           "absent)"),
            std::string::npos)
      << c.finding;
  EXPECT_NE(c.fix.find("linux-image-rt-amd64"), std::string::npos) << c.fix;
  in.require = true;
  EXPECT_EQ(kernel_check(in, tree.files()).level, CheckLevel::Refusal);
  tree.write("/sys/kernel/realtime", "1\n");
  c = kernel_check(in, tree.files());
  EXPECT_EQ(c.level, CheckLevel::Ok);
  EXPECT_EQ(c.finding, "PREEMPT_RT (6.1.0-test-amd64)");
}

TEST(Preflight, TheServoCpuMustBePinnedOnlineAndIsolated) {
  Tree tree("cpu");
  tree.write("/sys/devices/system/cpu/online", "0-3\n");
  tree.write("/sys/devices/system/cpu/isolated", "\n");
  EXPECT_EQ(cpu_check(PreflightInputs{}, tree.files()).level, CheckLevel::Warning);
  EXPECT_NE(cpu_check(PreflightInputs{}, tree.files()).finding.find("not pinned"),
            std::string::npos);
  EXPECT_EQ(cpu_check(pinned_to(7), tree.files()).level, CheckLevel::Refusal);
  auto c = cpu_check(pinned_to(3), tree.files());
  EXPECT_EQ(c.level, CheckLevel::Warning);
  EXPECT_NE(c.finding.find("CPU 3 is not isolated (isolated: none)"), std::string::npos)
      << c.finding;
  EXPECT_NE(c.fix.find("isolcpus=3 nohz_full=3 rcu_nocbs=3"), std::string::npos) << c.fix;
  tree.write("/sys/devices/system/cpu/isolated", "2-3\n");
  tree.write("/sys/devices/system/cpu/nohz_full", "2-3\n");
  c = cpu_check(pinned_to(3), tree.files());
  EXPECT_EQ(c.level, CheckLevel::Ok);
  EXPECT_EQ(c.finding, "CPU 3 isolated (isolcpus, nohz_full)");
}

TEST(Preflight, TheGovernorIsPerformanceOrThereIsNone) {
  Tree tree("governor");
  EXPECT_EQ(governor_check(pinned_to(1), tree.files()).level, CheckLevel::NotApplicable);
  tree.write("/sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "powersave\n");
  const auto c = governor_check(pinned_to(1), tree.files());
  EXPECT_EQ(c.level, CheckLevel::Warning);
  EXPECT_NE(c.finding.find("CPU 1 governor: powersave"), std::string::npos) << c.finding;
  EXPECT_NE(c.fix.find("cpupower frequency-set -g performance"), std::string::npos);
  tree.write("/sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "performance\n");
  EXPECT_EQ(governor_check(pinned_to(1), tree.files()).level, CheckLevel::Ok);
}

TEST(Preflight, TheBoardsInterruptThreadMustBeAboveTheServoThreadAndOnItsCpu) {
  Tree tree("irq");
  PreflightInputs in = pinned_to(2);
  in.comedi_devices = {"/dev/comedi0"};
  tree.write("/sys/class/comedi/comedi0/device/irq", "17\n");
  tree.link("/sys/class/comedi/comedi0/device/driver", "../../../bus/pci/drivers/ni_pcimio");
  tree.write("/proc/irq/17/smp_affinity_list", "0-1\n");
  tree.irq_thread(123, "irq/17-ni_pcimio", 50, 1);
  auto checks = interrupt_checks(in, tree.files());
  ASSERT_EQ(checks.size(), 1U);
  EXPECT_EQ(checks[0].level, CheckLevel::Warning);
  EXPECT_NE(checks[0].finding.find("/dev/comedi0 (ni_pcimio) IRQ 17: thread 123 SCHED_FIFO 50, "
                                   "not above the servo thread's 80"),
            std::string::npos)
      << checks[0].finding;
  EXPECT_NE(checks[0].finding.find("affinity 0-1 leaves out the servo CPU 2"), std::string::npos);
  EXPECT_NE(checks[0].fix.find("chrt -f -p 85 123"), std::string::npos) << checks[0].fix;
  EXPECT_NE(checks[0].fix.find("echo 2 > /proc/irq/17/smp_affinity_list"), std::string::npos);

  tree.irq_thread(123, "irq/17-ni_pcimio", 90, 1);
  tree.write("/proc/irq/17/smp_affinity_list", "2\n");
  checks = interrupt_checks(in, tree.files());
  EXPECT_EQ(checks[0].level, CheckLevel::Ok) << checks[0].finding;

  in.comedi_devices = {};
  EXPECT_EQ(interrupt_checks(in, tree.files())[0].level, CheckLevel::NotApplicable);
}

TEST(Preflight, AHardInterruptWithoutAThreadIsNamedSo) {
  Tree tree("hardirq");
  PreflightInputs in = pinned_to(0);
  in.comedi_devices = {"/dev/comedi1"};
  tree.write("/sys/class/comedi/comedi1/device/irq", "19\n");
  const auto checks = interrupt_checks(in, tree.files());
  EXPECT_EQ(checks[0].level, CheckLevel::Ok);
  EXPECT_NE(checks[0].finding.find("IRQ 19: not threaded"), std::string::npos) << checks[0].finding;
}

TEST(Preflight, MemoryLockAndPriorityLimits) {
  PreflightInputs in;
  ProcessLimits none;
  none.memlock = 64U << 10U;
  none.rtprio = 0;
  EXPECT_EQ(memlock_check(in, none).level, CheckLevel::Warning);
  EXPECT_NE(memlock_check(in, none).fix.find("LimitMEMLOCK=infinity"), std::string::npos);
  EXPECT_EQ(rtprio_check(in, none).level, CheckLevel::Warning);
  EXPECT_NE(rtprio_check(in, none).fix.find("LimitRTPRIO=80"), std::string::npos);
  in.require = true;
  EXPECT_EQ(memlock_check(in, none).level, CheckLevel::Refusal);
  EXPECT_EQ(rtprio_check(in, none).level, CheckLevel::Refusal);
  ProcessLimits unit;  // what the shipped unit gives
  unit.memlock = RLIM_INFINITY;
  unit.rtprio = 90;
  EXPECT_EQ(memlock_check(in, unit).level, CheckLevel::Ok);
  EXPECT_EQ(rtprio_check(in, unit).level, CheckLevel::Ok);
  ProcessLimits root;
  root.cap_ipc_lock = root.cap_sys_nice = true;
  EXPECT_EQ(memlock_check(in, root).finding, "CAP_IPC_LOCK");
  EXPECT_EQ(rtprio_check(in, root).finding, "CAP_SYS_NICE");
}

TEST(Preflight, LatencyIsGradedAgainstThePeriod) {
  PreflightInputs in;  // 1 kHz: 1000 us
  LatencyMeasure m;
  m.samples = 1000;
  m.fifo = true;
  m.max_us = 60;
  EXPECT_EQ(latency_check(in, m, 1.0).level, CheckLevel::Ok);
  m.max_us = 300;
  EXPECT_EQ(latency_check(in, m, 1.0).level, CheckLevel::Warning);
  m.max_us = 700;
  const auto c = latency_check(in, m, 1.0);
  EXPECT_EQ(c.level, CheckLevel::Refusal);
  EXPECT_NE(c.finding.find("max 700 us"), std::string::npos) << c.finding;
  EXPECT_NE(c.finding.find("70 % of the 1000 us period"), std::string::npos) << c.finding;
  m.error = "cannot create the servo thread";
  EXPECT_EQ(latency_check(in, m, 1.0).level, CheckLevel::Refusal);
}

TEST(Preflight, AShortMeasurementOnThisMachineCountsEveryPeriod) {
  PreflightInputs in;
  const LatencyMeasure m = measure_latency(in, 0.2);
  ASSERT_TRUE(m.error.empty()) << m.error;
  EXPECT_EQ(m.samples, 200);
  EXPECT_GE(m.max_us, m.p99_us);
  EXPECT_GE(m.p99_us, 0.0);
}

TEST(Preflight, TheReportCountsRefusalsAndWarnings) {
  const std::vector<PreflightCheck> checks{
      {"kernel", CheckLevel::Refusal, "not a PREEMPT_RT kernel", "boot one"},
      {"servo CPU", CheckLevel::Warning, "not pinned", "pin it"},
      {"memory lock", CheckLevel::Ok, "CAP_IPC_LOCK", ""}};
  const std::string text = format_preflight(checks);
  EXPECT_NE(text.find("  kernel         refusal  not a PREEMPT_RT kernel\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("fix: boot one\n"), std::string::npos) << text;
  EXPECT_NE(text.find("result: 1 refusal(s), 1 warning(s): this machine cannot run the servo "
                      "loop on time as configured"),
            std::string::npos)
      << text;
  EXPECT_TRUE(any_refusal(checks));
}

struct NoTick {
  int ticks = 0;
  void operator()(const TickInfo&) noexcept { ++ticks; }
};

TEST(Preflight, RequireRefusesToStartOnAKernelWithoutPreemptRtAndNoTickRuns) {
  Tree tree("startup");
  NoTick tick;
  RunnerOptions options;
  options.realtime.require = true;
  options.max_ticks = 10;
  options.system = tree.files();
  RtRunner<NoTick> runner(options, tick);
  const RtReport report = runner.start();
  runner.stop();
  EXPECT_FALSE(report.ok());
  EXPECT_NE(report.refusal.find("kernel: not a PREEMPT_RT kernel"), std::string::npos)
      << report.refusal;
  EXPECT_NE(report.refusal.find("refusing to start because realtime.require is true"),
            std::string::npos);
  EXPECT_EQ(tick.ticks, 0);
}

}  // namespace
}  // namespace shake::daemon::rt::preflight_test
