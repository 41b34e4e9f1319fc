// After any restart the daemon starts with hydraulics off and the servo off, and says in its
// log and `status` why it last stopped (previous_exit), from the marker in its data folder
// that an orderly shutdown and the unit's ExecStopPost (`--record-exit`) write.
#include <gtest/gtest.h>

#include <string>

#include "daemon_process.hpp"

namespace shake::test::previous_exit_test {
namespace {

json status_of(const DaemonProcess& d) {
  UnixClient c(d.socket());
  return request(c, {{"cmd", "status"}});
}

/// SIGKILL once the daemon serves (its socket accepts before the servo thread runs and the
/// marker says `running`; a status reply comes after both).
void kill_running(DaemonProcess& d) {
  ASSERT_EQ(status_of(d)["ok"], true);
  EXPECT_EQ(d.stop(SIGKILL), 128 + SIGKILL);
}

/// `shaketabled --record-exit` as ExecStopPost runs it, with systemd's variables.
ProcessResult record_exit(const DaemonProcess& d, const std::string& env) {
  return run_process(env + " " + SHAKETABLED + " --config " + d.rig() + " --data-dir " +
                     (d.dir() / "data").string() + " --record-exit");
}

TEST(DaemonPreviousExit, ACleanStopIsSaidAtTheNextStart) {
  DaemonProcess d;
  EXPECT_EQ(status_of(d)["previous_exit"], "unknown") << "the first start knows of none";
  EXPECT_EQ(d.stop(SIGTERM), 0);
  d.start();
  const json s = status_of(d);
  EXPECT_EQ(s["previous_exit"], "clean") << s.dump();
  EXPECT_NE(d.log().find("previous exit: clean"), std::string::npos) << d.log();
}

TEST(DaemonPreviousExit, AfterAKillThePressureStaysOffAndTheLogSaysWhy) {
  DaemonProcess d;
  {
    UnixClient c(d.socket());
    ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  }
  EXPECT_EQ(d.stop(SIGKILL), 128 + SIGKILL);
  d.start();
  const json s = status_of(d);
  EXPECT_EQ(s["previous_exit"], "unknown") << s.dump();
  EXPECT_EQ(s["hydraulics"], "off") << "never re-pressurised on its own: " << s.dump();
  EXPECT_EQ(s["servo_mode"], "off") << s.dump();
  EXPECT_NE(d.log().find("previous exit: unknown; started with hydraulics off and the servo off"),
            std::string::npos)
      << d.log();
}

TEST(DaemonPreviousExit, TheUnitsStopHookRecordsAWatchdogKillOrASignal) {
  DaemonProcess d;
  kill_running(d);
  const ProcessResult r =
      record_exit(d, "SERVICE_RESULT=watchdog EXIT_CODE=killed EXIT_STATUS=ABRT");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("previous exit: watchdog"), std::string::npos) << r.output;
  d.start();
  EXPECT_EQ(status_of(d)["previous_exit"], "watchdog");

  kill_running(d);
  record_exit(d, "SERVICE_RESULT=signal EXIT_CODE=killed EXIT_STATUS=KILL");
  d.start();
  EXPECT_EQ(status_of(d)["previous_exit"], "signal KILL");

  kill_running(d);
  record_exit(d, "SERVICE_RESULT=core-dump EXIT_CODE=dumped EXIT_STATUS=SEGV");
  d.start();
  EXPECT_EQ(status_of(d)["previous_exit"], "crash");

  // An orderly stop wrote `clean` itself: the hook leaves it.
  EXPECT_EQ(d.stop(SIGTERM), 0);
  record_exit(d, "SERVICE_RESULT=success EXIT_CODE=exited EXIT_STATUS=0");
  d.start();
  EXPECT_EQ(status_of(d)["previous_exit"], "clean");
}

}  // namespace
}  // namespace shake::test::previous_exit_test
