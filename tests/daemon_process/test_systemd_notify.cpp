// The daemon's side of Type=notify, without systemd: a datagram socket stands in for
// NOTIFY_SOCKET. The servo loop runs on the real clock here (no --virtual-time).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>

#include "daemon_process.hpp"

namespace shake::test {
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

}  // namespace
}  // namespace shake::test
