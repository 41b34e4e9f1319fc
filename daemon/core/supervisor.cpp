#include "daemon/core/supervisor.hpp"

#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/signalfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include "config/rig_config.hpp"
#include "daemon/core/daemon_core.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon {
namespace {

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int block_termination_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  if (const int rc = pthread_sigmask(SIG_BLOCK, &set, nullptr); rc != 0) {
    throw std::runtime_error(std::string("pthread_sigmask: ") + std::strerror(rc));
  }
  const int fd = signalfd(-1, &set, SFD_CLOEXEC);
  if (fd < 0) throw std::runtime_error(std::string("signalfd: ") + std::strerror(errno));
  return fd;
}

Supervisor::Supervisor(int signal_fd, RigSession& session, DaemonCore& core)
    : signal_fd_(signal_fd),
      session_(session),
      core_(core),
      gate_(session.rig().daemon.watchdog_progress_s, session.progress_ticks(), monotonic_s()) {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
}

int Supervisor::run() {
  constexpr int kPollMs = 50;
  double last_ping = 0;
  bool warned = false;
  for (;;) {
    pollfd p{signal_fd_, POLLIN, 0};
    const int n = poll(&p, 1, kPollMs);
    if (n > 0 && (p.revents & POLLIN)) {
      signalfd_siginfo info{};
      if (read(signal_fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        return static_cast<int>(info.ssi_signo);
      }
    }
    core_.poll();
    if (watchdog_usec_ == 0) continue;
    const double now = monotonic_s();
    if (now - last_ping < static_cast<double>(watchdog_usec_) / 2e6) continue;
    const bool idle_virtual = session_.virtual_time() && session_.status().run_id == 0;
    if (gate_.may_ping(session_.progress_ticks(), now, idle_virtual)) {
      sd_notify(0, "WATCHDOG=1");
      last_ping = now;
      warned = false;
    } else if (!warned) {
      spdlog::error("servo loop made no progress for {} s: watchdog not pinged",
                    session_.rig().daemon.watchdog_progress_s);
      warned = true;
    }
  }
}

}  // namespace shake::daemon
