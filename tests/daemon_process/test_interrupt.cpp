// Ctrl-C on a shakectl that waits for a command moving the table: the first sends stop and
// says so, a second sends abort; --detach leaves the run going. Before, SIGINT ended shakectl
// and the campaign went on, silently.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "daemon_process.hpp"

namespace shake::test::interrupt_test {
namespace {

/// shakectl with `args` in the daemon's folder, its output into `out`.
pid_t spawn_shakectl(const DaemonProcess& d, const std::vector<std::string>& args,
                     const fs::path& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    if (chdir(d.dir().c_str()) != 0) _exit(126);
    std::vector<std::string> all = {SHAKECTL, "--socket", d.socket()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(SHAKECTL, argv.data());
    _exit(127);
  }
  return pid;
}

/// The exit status, or -1 when it has not exited within `timeout`.
int wait_exit(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

/// Until `text` is in the file (or the time is up).
bool wait_text(const fs::path& file, const std::string& text,
               std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (read_file(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// A campaign by shakectl, half-way into its first control run when this returns.
struct RunningCampaign {
  explicit RunningCampaign(DaemonProcess& d, std::vector<std::string> extra = {})
      : events(d.socket()), control(d.socket()) {
    EXPECT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
    EXPECT_EQ(request(control, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
    out = d.dir() / "camp";
    log = d.dir() / "shakectl.out";
    std::vector<std::string> args = extra;
    args.insert(args.end(), {"campaign", "--reference", d.make_reference(4.0), "--identify",
                             "--method", "adaptive", "--iterations", "5", "--out", out.string()});
    pid = spawn_shakectl(d, args, log);
    EXPECT_TRUE(wait_event(events, [](const json& e) {
      return e["event"] == "progress" && e["stage"] == "iter_0" && e["fraction"] > 0.5;
    })) << read_file(log);
  }
  UnixClient events, control;
  fs::path out, log;
  pid_t pid = -1;
};

TEST(ShakectlInterrupt, TheFirstCtrlCStopsTheCampaignAndSaysSo) {
  DaemonProcess d;
  RunningCampaign c(d);
  ASSERT_EQ(kill(c.pid, SIGINT), 0);
  const int code = wait_exit(c.pid);
  const std::string said = read_file(c.log);
  EXPECT_NE(code, -1) << "shakectl waited for the reply and ended: " << said;
  EXPECT_NE(said.find("stop sent"), std::string::npos) << said;
  const json s = json::parse(read_file(c.out / "summary.json"));
  EXPECT_EQ(s["result"], "aborted") << s.dump();
  EXPECT_NE(s["reason"].get<std::string>().find("stopped"), std::string::npos)
      << "ramped down (stop), not cut: " << s["reason"];
  const json status = request(c.control, {{"cmd", "status"}});
  EXPECT_TRUE(status["job"].is_null()) << "nothing runs any more: " << status.dump();
}

TEST(ShakectlInterrupt, ASecondCtrlCAborts) {
  DaemonProcess d;
  RunningCampaign c(d);
  // In virtual time the stop's ramp-down would end the run before a second Ctrl-C: the daemon
  // is held (SIGSTOP) while both go, and reads the stop and the abort once it goes on.
  ASSERT_EQ(kill(d.pid(), SIGSTOP), 0);
  ASSERT_EQ(kill(c.pid, SIGINT), 0);
  ASSERT_TRUE(wait_text(c.log, "stop sent")) << read_file(c.log);
  ASSERT_EQ(kill(c.pid, SIGINT), 0);
  ASSERT_TRUE(wait_text(c.log, "abort sent")) << read_file(c.log);
  ASSERT_EQ(kill(d.pid(), SIGCONT), 0);
  const int code = wait_exit(c.pid);
  const std::string said = read_file(c.log);
  EXPECT_NE(code, -1) << "shakectl waited for the reply and ended: " << said;
  const json s = json::parse(read_file(c.out / "summary.json"));
  EXPECT_EQ(s["result"], "aborted") << s.dump();
  const json status = request(c.control, {{"cmd", "status"}});
  EXPECT_TRUE(status["job"].is_null()) << status.dump();
}

TEST(ShakectlInterrupt, DetachLeavesTheCampaignRunning) {
  DaemonProcess d;
  RunningCampaign c(d, {"--detach"});
  ASSERT_EQ(kill(c.pid, SIGINT), 0);
  EXPECT_EQ(wait_exit(c.pid), 130);
  EXPECT_NE(read_file(c.log).find("detached"), std::string::npos) << read_file(c.log);
  const json status = request(c.control, {{"cmd", "status"}});
  EXPECT_EQ(status["job"], "campaign") << "still running: " << status.dump();
  EXPECT_EQ(request(c.control, {{"cmd", "stop"}})["ok"], true);
}

}  // namespace
}  // namespace shake::test::interrupt_test
