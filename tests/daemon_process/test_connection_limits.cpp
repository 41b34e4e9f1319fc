// Stop and abort always get through (issue 24): one user's connections past
// daemon.max_connections_per_user are refused, and shakectl says the daemon's reason rather
// than a reset; with every connection taken by one user, another user's `stop` still gets in.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <memory>
#include <vector>

#include "daemon_process.hpp"
#include "support/as_nobody.hpp"

namespace shake::test::connection_limits_test {
namespace {

TEST(DaemonConnectionLimits, PastItsCapAUsersShakectlIsRefusedAndSaysWhy) {
  DaemonProcess d(test_rig_text("  max_connections_per_user: 2\n"));
  UnixClient a(d.socket());
  auto b = std::make_unique<UnixClient>(d.socket());
  ASSERT_EQ(request(a, {{"cmd", "status"}})["ok"], true);
  ASSERT_EQ(request(*b, {{"cmd", "status"}})["ok"], true);
  const ProcessResult r = d.ctl("status");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("this user holds 2 connections, the most one user may (2)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("closed the connection before replying"), std::string::npos)
      << r.output;
  b.reset();
  const ProcessResult again = d.ctl("status");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonConnectionLimits, AViewerHoldingEveryConnectionCannotKeepTheOperatorFromStop) {
  const auto nobody = nobody_if_root();
  if (!nobody) GTEST_SKIP() << kNeedsNobody;
  DaemonProcess d(test_rig_text("  socket_group: " + nobody->group +
                                "\n  motion_users: [root]\n  motion_groups: []\n" +
                                "  max_connections: 6\n  max_connections_per_user: 6\n"));
  {
    UnixClient root(d.socket());
    ASSERT_EQ(request(root, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  }
  // A viewer (nobody) takes all 6 connections and keeps them, idle after one status each.
  int ready[2];
  int done[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(done), 0);
  const pid_t child = fork();
  if (child == 0) {
    close(ready[0]);
    close(done[1]);
    if (!become(*nobody)) _exit(10);
    std::vector<std::unique_ptr<UnixClient>> held;
    for (int i = 0; i < 6; ++i) {
      held.push_back(std::make_unique<UnixClient>(d.socket()));
      if (request(*held.back(), {{"cmd", "status"}})["ok"] != true) _exit(11);
    }
    const char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(12);
    char wait = 0;
    [[maybe_unused]] const auto n = read(done[0], &wait, 1);  // until the parent is done
    _exit(0);
  }
  close(ready[1]);
  close(done[0]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1) << "the viewer holds its 6 connections";
  const ProcessResult stop = d.ctl("stop");
  const ProcessResult off = d.ctl("hydraulics off");
  const ProcessResult status = d.ctl("--json status");
  close(done[1]);
  int st = 0;
  waitpid(child, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "10 setuid, 11 status, 12 pipe";
  EXPECT_EQ(stop.exit_code, 0) << stop.output;
  EXPECT_EQ(off.exit_code, 0) << off.output;
  EXPECT_NE(status.output.find("\"hydraulics\":\"off\""), std::string::npos) << status.output;
  const std::string log = d.log();
  EXPECT_NE(log.find("displaced"), std::string::npos) << "the displacement is logged: " << log;
  EXPECT_EQ(d.stop(), 0) << log;
}

}  // namespace
}  // namespace shake::test::connection_limits_test
