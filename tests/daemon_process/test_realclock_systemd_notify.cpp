// The daemon's side of Type=notify, without systemd: a datagram socket stands in for
// NOTIFY_SOCKET. The servo loop runs on the real clock here (no --virtual-time). Label
// `realclock`: run alone (RUN_SERIAL), with margins of a ping period or more.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>

#include "daemon_process.hpp"

namespace shake::test::realclock_systemd_notify_test {
namespace {

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~NotifySocket() {
    close(fd_);
    unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] bool bound() const { return bound_; }
  /// The next datagram, or nothing after `timeout`.
  std::optional<std::string> next(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
    return n > 0 ? std::optional<std::string>(std::string(buffer, static_cast<std::size_t>(n)))
                 : std::nullopt;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST(DaemonSystemd, ReadyOnceTheServoThreadRunsThenWatchdogPingsThenStopping) {
  char tmpl[] = "/tmp/shake-notify-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  NotifySocket notify(dir + "/notify");
  ASSERT_TRUE(notify.bound());
  DaemonProcess::Launch launch;
  launch.virtual_time = false;
  launch.env = {{"NOTIFY_SOCKET", dir + "/notify"}, {"WATCHDOG_USEC", "200000"}};
  DaemonProcess d(test_rig_text(), launch);

  const auto ready = notify.next(std::chrono::seconds(10));
  ASSERT_TRUE(ready) << d.log();
  EXPECT_NE(ready->find("READY=1"), std::string::npos) << *ready;
  UnixClient c(d.socket());
  const json s0 = request(c, {{"cmd", "status"}});
  EXPECT_GT(s0["tick"].get<std::uint64_t>(), 0u) << "the servo thread runs when READY=1 comes";

  // WATCHDOG=1 at half of WATCHDOG_USEC while the loop advances on the real clock.
  int pings = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(800);
  while (std::chrono::steady_clock::now() < until) {
    if (const auto m = notify.next(std::chrono::milliseconds(300)); m && *m == "WATCHDOG=1") {
      ++pings;
    }
  }
  EXPECT_GE(pings, 4) << "every 100 ms over 800 ms";
  EXPECT_LE(pings, 10);
  const json s1 = request(c, {{"cmd", "status"}});
  EXPECT_GT(s1["tick"].get<std::uint64_t>(), s0["tick"].get<std::uint64_t>() + 500)
      << "1 kHz on the real clock";
  EXPECT_FALSE(s1["virtual_time"].get<bool>());

  EXPECT_EQ(d.stop(SIGINT), 0) << d.log();
  bool stopping = false;
  while (const auto m = notify.next(std::chrono::milliseconds(200))) {
    stopping = stopping || m->find("STOPPING=1") != std::string::npos;
  }
  EXPECT_TRUE(stopping);
  EXPECT_NE(d.log().find("SIGINT: shutting down"), std::string::npos) << d.log();
  fs::remove_all(dir);
}

TEST(DaemonSystemd, AHungServoLoopStopsTheWatchdogAndLatchesTheDeadlineFault) {
  // The simulated DAQ read hangs for 2 s, 1 s after start (backend.sim.faults io_hang). With
  // WatchdogSec 0.2 s and watchdog_progress_s 0.3 the pings stop ~0.3 s into the hang, which
  // is when systemd would kill and restart the daemon; here the stand-in only listens, so
  // the loop comes back, counts ~2000 missed periods, latches the deadline fault, and the pings
  // resume with it.
  char tmpl[] = "/tmp/shake-notify-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  NotifySocket notify(dir + "/notify");
  ASSERT_TRUE(notify.bound());
  std::string rig = test_rig_text();
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{
            "faults: []", "faults: [{time_s: 1.0, kind: io_hang, duration_s: 2.0}]"},
        {"watchdog_progress_s: 1.0", "watchdog_progress_s: 0.3"}}) {
    const auto at = rig.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    rig.replace(at, from.size(), to);
  }
  DaemonProcess::Launch launch;
  launch.virtual_time = false;
  launch.env = {{"NOTIFY_SOCKET", dir + "/notify"}, {"WATCHDOG_USEC", "200000"}};
  DaemonProcess d(rig, launch);

  using clock = std::chrono::steady_clock;
  std::vector<double> pings;  // seconds since READY=1
  const auto ready = notify.next(std::chrono::seconds(10));
  ASSERT_TRUE(ready && ready->find("READY=1") != std::string::npos) << d.log();
  const auto t0 = clock::now();
  while (clock::now() - t0 < std::chrono::milliseconds(4500)) {
    if (const auto m = notify.next(std::chrono::milliseconds(100)); m && *m == "WATCHDOG=1") {
      pings.push_back(std::chrono::duration<double>(clock::now() - t0).count());
    }
  }
  ASSERT_GE(pings.size(), 4u) << d.log();
  double longest_gap = 0, gap_end = 0;
  for (std::size_t i = 1; i < pings.size(); ++i) {
    if (pings[i] - pings[i - 1] > longest_gap) {
      longest_gap = pings[i] - pings[i - 1];
      gap_end = pings[i];
    }
  }
  // 2 s of hang minus the 0.3 s grace, give or take a ping period.
  EXPECT_GE(longest_gap, 1.4) << "the watchdog was pinged through a hung servo loop";
  EXPECT_LE(longest_gap, 2.5);
  EXPECT_GT(pings.back(), gap_end) << "pings resume once the loop runs again";
  EXPECT_NE(d.log().find("servo loop made no progress for 0.3 s: watchdog not pinged"),
            std::string::npos)
      << d.log();

  UnixClient c(d.socket());
  const json s = request(c, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "fault") << s.dump();
  EXPECT_EQ(s["fault"], "deadline") << s.dump();
  EXPECT_NE(d.log().find("consecutive missed periods"), std::string::npos) << d.log();
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shake::test::realclock_systemd_notify_test
