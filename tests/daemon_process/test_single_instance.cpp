// One daemon per socket: a second shaketabled started on the socket of a running, pressurised
// one is refused before it opens a board, names the first's PID, and leaves the socket, so
// that the first can still be stopped; a socket file the daemon did not bind is never removed.
#include <gtest/gtest.h>

#include <string>

#include "daemon_process.hpp"

namespace shake::test::single_instance_test {
namespace {

ProcessResult second_daemon(const DaemonProcess& first) {
  return run_process(std::string(SHAKETABLED) + " --config " + first.rig() + " --socket " +
                     first.socket() + " --data-dir " + (first.dir() / "data2").string() +
                     " --virtual-time");
}

TEST(DaemonSingleInstance, ASecondDaemonOnTheSocketIsRefusedAndTheFirstStillObeys) {
  DaemonProcess d;
  UnixClient c(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const ProcessResult second = second_daemon(d);
  EXPECT_NE(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("pid " + std::to_string(d.pid())), std::string::npos)
      << "names the first daemon: " << second.output;
  EXPECT_FALSE(fs::exists(d.dir() / "data2")) << "the refused daemon made nothing";
  ASSERT_TRUE(fs::exists(d.socket())) << "the first's socket is still there";
  // The first still answers, on a new connection too, and stops its hydraulics.
  UnixClient after(d.socket());
  ASSERT_TRUE(after.connected());
  const json s = request(after, {{"cmd", "status"}});
  EXPECT_EQ(s["ok"], true) << s.dump();
  EXPECT_EQ(request(after, {{"cmd", "hydraulics"}, {"state", "off"}})["ok"], true);
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
}

TEST(DaemonSingleInstance, AfterAKillTheNextDaemonTakesOverTheStaleSocket) {
  DaemonProcess d;
  EXPECT_EQ(d.stop(SIGKILL), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(d.socket())) << "a killed daemon leaves its socket file";
  d.start();  // the kernel dropped the lock with the process: the stale socket is replaced
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected()) << d.log();
  EXPECT_EQ(request(c, {{"cmd", "status"}})["ok"], true);
}

TEST(DaemonSingleInstance, ASocketPutInPlaceOfItsOwnIsNotRemovedAtExit) {
  DaemonProcess d;
  // Someone replaces the daemon's socket file (by hand, or an older daemon without the lock).
  ASSERT_EQ(unlink(d.socket().c_str()), 0);
  { std::ofstream(d.socket() + ".other") << "x"; }
  ASSERT_EQ(rename((d.socket() + ".other").c_str(), d.socket().c_str()), 0);
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
  EXPECT_TRUE(fs::exists(d.socket())) << "the file the daemon did not make stays";
}

}  // namespace
}  // namespace shake::test::single_instance_test
