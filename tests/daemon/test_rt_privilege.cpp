// Real-time privilege: granted, missing (warn and run), missing with realtime.require (refuse).
//
// The tests run as root here. Root keeps CAP_SYS_NICE, so lowering RLIMIT_RTPRIO alone does
// not take SCHED_FIFO away (the first test shows it); to remove the privilege for real, a forked
// child lowers RLIMIT_RTPRIO to 0 and then drops to uid/gid 65534, which clears every capability.
// As non-root the rlimit alone is enough. Each scenario runs in its own child process so that
// the test binary itself is never locked in memory or demoted.
#include <grp.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "daemon/rt/rt_runner.hpp"
#include "daemon/rt/rt_thread.hpp"

namespace rt_privilege_test {
namespace {

using namespace shake::daemon::rt;

struct ChildResult {
  int exit_code = -1;
  std::string text;
};

// Runs `body` in a forked child; its returned text comes back through a pipe.
ChildResult in_child(const std::function<std::string()>& body) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const std::string text = body();
    const auto n = write(fds[1], text.data(), text.size());
    close(fds[1]);
    _exit(n == static_cast<ssize_t>(text.size()) ? 0 : 3);
  }
  close(fds[1]);
  ChildResult result;
  char buf[4096];
  for (ssize_t n = 0; (n = read(fds[0], buf, sizeof buf)) > 0;) {
    result.text.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// In the child: no SCHED_FIFO from now on. Returns "" or what failed.
std::string drop_rt_privilege() {
  const rlimit none{0, 0};
  if (setrlimit(RLIMIT_RTPRIO, &none) != 0) return "setrlimit(RLIMIT_RTPRIO) failed";
  if (geteuid() == 0) {
    constexpr uid_t kNobody = 65534;
    if (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 || setuid(kNobody) != 0) {
      return "dropping root failed";
    }
  }
  // Proof that the privilege is really gone for this process.
  sched_param p{};
  p.sched_priority = 80;
  if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) return "SCHED_FIFO still allowed";
  return "";
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

struct CountingTick {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<int> policy{-1};
  void operator()(const TickInfo& info) noexcept {
    if (info.tick == 0) {  // what the RT thread itself runs as
      int pol = -1;
      sched_param p{};
      pthread_getschedparam(pthread_self(), &pol, &p);
      policy.store(pol);
    }
    ticks.fetch_add(1);
  }
};

/// A /sys tree of a PREEMPT_RT kernel (only /sys/kernel/realtime), made once per process.
std::string rt_kernel_tree() {
  static const std::string root = [] {
    const auto dir =
        std::filesystem::temp_directory_path() / ("shake-rt-tree-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir / "sys/kernel");
    std::ofstream(dir / "sys/kernel/realtime") << "1\n";
    return dir.string();
  }();
  return root;
}

RunnerOptions real_time_options(bool require, std::uint64_t ticks) {
  RunnerOptions o;
  o.realtime.priority = 80;
  o.realtime.require = require;
  o.hardening.require = require;
  o.hardening.heap_prefault_bytes = 1U << 20U;
  o.max_ticks = ticks;
  return o;
}

TEST(RtPrivilege, AsRootTheRtprioLimitAloneDoesNotRemoveThePrivilege) {
  if (geteuid() != 0) GTEST_SKIP() << "only meaningful as root";
  const auto r = in_child([] {
    const rlimit none{0, 0};
    setrlimit(RLIMIT_RTPRIO, &none);
    RtThread thread;
    const RtReport report = thread.start(RtThreadOptions{}, [] {});
    thread.join();
    return std::string(thread.policy() == SCHED_FIFO ? "fifo" : "other") +
           (report.ok() ? "" : " refused");
  });
  EXPECT_EQ(r.text, "fifo") << "CAP_SYS_NICE overrides RLIMIT_RTPRIO; hence the uid drop below";
}

TEST(RtPrivilege, WithoutThePrivilegeTheLoopStillRunsWithAWarning) {
  const auto r = in_child([] {
    const std::string dropped = drop_rt_privilege();
    if (!dropped.empty()) return "error: " + dropped;
    CountingTick tick;
    RtRunner<CountingTick> runner(real_time_options(false, 30), tick);
    const RtReport report = runner.start();
    runner.wait();
    std::ostringstream out;
    out << "ok=" << report.ok() << " ticks=" << tick.ticks.load()
        << " policy=" << (tick.policy.load() == SCHED_OTHER ? "other" : "not-other") << "\n"
        << join(report.warnings);
    return out.str();
  });
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.text.find("error:"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("ok=1 ticks=30 policy=other"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("SCHED_FIFO priority 80 refused: Operation not permitted (errno 1)"),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("running without it"), std::string::npos) << r.text;
}

TEST(RtPrivilege, RequireRefusesToStartTheThreadWithAClearMessage) {
  const auto r = in_child([] {
    const std::string dropped = drop_rt_privilege();
    if (!dropped.empty()) return "error: " + dropped;
    bool body_ran = false;
    RtThreadOptions options;
    options.require = true;
    RtThread thread;
    const RtReport report = thread.start(options, [&body_ran] { body_ran = true; });
    thread.join();
    return "started=" + std::to_string(thread.started() || body_ran) + "\n" + report.refusal;
  });
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.text.rfind("started=0\n", 0), 0U) << r.text;
  EXPECT_NE(r.text.find("SCHED_FIFO priority 80 refused: Operation not permitted"),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("refusing to start because realtime.require is true"), std::string::npos)
      << r.text;
}

TEST(RtPrivilege, RequireRefusesTheWholeRunnerAndNoTickRuns) {
  const auto r = in_child([] {
    const std::string dropped = drop_rt_privilege();
    if (!dropped.empty()) return "error: " + dropped;
    CountingTick tick;
    RunnerOptions options = real_time_options(true, 30);
    options.system.root = rt_kernel_tree();  // the privilege refuses here, not the kernel
    RtRunner<CountingTick> runner(options, tick);
    const RtReport report = runner.start();
    runner.stop();
    return "ok=" + std::to_string(report.ok()) + " ticks=" + std::to_string(tick.ticks.load()) +
           "\n" + report.refusal;
  });
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.text.rfind("ok=0 ticks=0\n", 0), 0U) << r.text;
  EXPECT_NE(r.text.find("realtime.require is true"), std::string::npos) << r.text;
  EXPECT_EQ(r.text.find("PREEMPT_RT"), std::string::npos)
      << r.text;  // the privilege, not the kernel
}

TEST(RtPrivilege, WithThePrivilegeOnlyTheServoThreadIsFifoAndPinned) {
  const auto r = in_child([] {
    CountingTick tick;
    RunnerOptions options = real_time_options(true, 50);
    options.realtime.cpu = 0;
    // realtime.require refuses a kernel that is not PREEMPT_RT (test_preflight.cpp): the
    // privilege is what this test is about, on a tree that says the kernel is.
    options.system.root = rt_kernel_tree();
    RtRunner<CountingTick> runner(options, tick);
    const RtReport report = runner.start();
    if (!report.ok()) return "skip: " + report.refusal;
    runner.wait();
    std::ostringstream out;
    out << "ticks=" << tick.ticks.load()
        << " rt=" << (tick.policy.load() == SCHED_FIFO ? "fifo" : "other")
        << " prio=" << runner.thread().priority() << " pinned=" << runner.thread().pinned()
        << " main=" << (sched_getscheduler(0) == SCHED_OTHER ? "other" : "not-other") << "\n"
        << join(report.granted) << join(report.warnings);
    return out.str();
  });
  ASSERT_EQ(r.exit_code, 0);
  if (r.text.rfind("skip: ", 0) == 0) GTEST_SKIP() << r.text;
  EXPECT_NE(r.text.find("ticks=50 rt=fifo prio=80 pinned=1 main=other"), std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("mlockall(MCL_CURRENT|MCL_FUTURE)"), std::string::npos) << r.text;
}

TEST(RtPrivilege, AnAffinityTheKernelRejectsWarnsOrRefuses) {
  const auto r = in_child([] {
    RtThreadOptions options;
    options.realtime = false;
    options.cpu = CPU_SETSIZE - 1;  // a CPU this machine does not have
    RtThread lenient;
    const RtReport warned = lenient.start(options, [] {});
    lenient.join();
    options.require = true;
    RtThread strict;
    const RtReport refused = strict.start(options, [] {});
    strict.join();
    return "lenient_ok=" + std::to_string(warned.ok()) +
           " pinned=" + std::to_string(lenient.pinned()) +
           " strict_ok=" + std::to_string(refused.ok()) + "\n" + join(warned.warnings) +
           refused.refusal;
  });
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.text.find("lenient_ok=1 pinned=0 strict_ok=0"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("CPU affinity to CPU 1023 refused"), std::string::npos) << r.text;
}

}  // namespace
}  // namespace rt_privilege_test
