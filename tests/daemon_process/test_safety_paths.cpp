// Every way to stop works at every moment, and the socket thread never waits for the servo or
// job threads: pressurising is a state that abort, stop and `hydraulics off` cancel at once;
// anyone connected may stop (a hung servo loop: test_realclock_hung_loop.cpp).
#include <grp.h>
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "daemon_process.hpp"

namespace shake::test::safety_paths_test {
namespace {

using Clock = std::chrono::steady_clock;

/// A dwell at low pressure of 10 minutes of rig time: long enough, even in virtual time, to
/// see the state and cancel it.
std::string slow_pressure_rig() {
  return rig_with(test_rig_text(), "low_to_high_delay_s: 3.0", "low_to_high_delay_s: 600");
}

/// Polls status until the low stage is reached (the state is pressurising from the moment
/// the job starts, a moment before the pump is asked for the low stage) or the time is up.
bool wait_low_stage(UnixClient& c, std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const json s = request(c, {{"cmd", "status"}});
    if (s["state"] == "pressurising" && s["hydraulics"] == "low") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

/// Polls status until `state` or the time is up.
bool wait_state(UnixClient& c, const std::string& state,
                std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (request(c, {{"cmd", "status"}})["state"] == state) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(DaemonSafety, AbortCancelsHydraulicsOnWhilePressurising) {
  DaemonProcess d(slow_pressure_rig());
  UnixClient on(d.socket()), op(d.socket());
  on.send_line(json{{"id", "on"}, {"cmd", "hydraulics"}, {"state", "on"}}.dump());
  ASSERT_TRUE(wait_low_stage(op)) << d.log();
  const json s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["hydraulics"], "low");
  EXPECT_EQ(s["job"], "hydraulics");
  const auto t0 = Clock::now();
  const json abort = request(op, {{"cmd", "abort"}});
  EXPECT_EQ(abort["ok"], true) << abort.dump();
  EXPECT_EQ(abort["aborted"], "hydraulics");
  EXPECT_LT(seconds_since(t0), 1.0) << "abort answers at once";
  const auto line = on.read_line(std::chrono::seconds(30));
  ASSERT_TRUE(line) << d.log();
  const json reply = json::parse(*line);
  EXPECT_EQ(error_code(reply), "run_ended") << *line;
  EXPECT_NE(error_message(reply).find("cancelled"), std::string::npos) << *line;
  ASSERT_TRUE(wait_state(op, "idle"));
  const json after = request(op, {{"cmd", "status"}});
  EXPECT_EQ(after["hydraulics"], "off");
  EXPECT_EQ(after["servo_mode"], "off");
  EXPECT_LT(after["time_s"].get<double>(), 60.0) << "the 600 s dwell was not sat out";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonSafety, HydraulicsOffCancelsHydraulicsOnAndAnswersOncePressureIsOff) {
  DaemonProcess d(slow_pressure_rig());
  UnixClient on(d.socket()), op(d.socket());
  on.send_line(json{{"id", "on"}, {"cmd", "hydraulics"}, {"state", "on"}}.dump());
  ASSERT_TRUE(wait_state(op, "pressurising")) << d.log();
  const json off = request(op, {{"cmd", "hydraulics"}, {"state", "off"}});
  EXPECT_EQ(off["ok"], true) << off.dump();
  EXPECT_EQ(off["hydraulics"], "off");
  EXPECT_EQ(off["cancelled"], "hydraulics on") << off.dump();
  const json s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "idle") << s.dump();
  EXPECT_EQ(s["hydraulics"], "off");
  EXPECT_LT(s["supply_pressure_mpa"].get<double>(), 1.0) << "off means the pressure is down";
  const auto line = on.read_line(std::chrono::seconds(10));
  ASSERT_TRUE(line);
  EXPECT_EQ(error_code(json::parse(*line)), "run_ended") << *line;
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonSafety, StopCancelsHydraulicsOnToo) {
  DaemonProcess d(slow_pressure_rig());
  UnixClient on(d.socket()), op(d.socket());
  on.send_line(json{{"id", "on"}, {"cmd", "hydraulics"}, {"state", "on"}}.dump());
  ASSERT_TRUE(wait_state(op, "pressurising")) << d.log();
  EXPECT_EQ(request(op, {{"cmd", "stop"}})["stopping"], "hydraulics");
  const auto line = on.read_line(std::chrono::seconds(30));
  ASSERT_TRUE(line);
  EXPECT_EQ(error_code(json::parse(*line)), "run_ended") << *line;
  ASSERT_TRUE(wait_state(op, "idle"));
  EXPECT_EQ(request(op, {{"cmd", "status"}})["hydraulics"], "off");
  // And the next `hydraulics on` is not cancelled by the old stop.
  EXPECT_EQ(request(op, {{"cmd", "set"}, {"path", "servo.arm_ramp_s"}, {"value", 1.0}})["ok"],
            true);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonSafety, AnyoneConnectedMayStopAndAbortAndIsLogged) {
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr || getuid() != 0) {
    GTEST_SKIP() << "needs root (to act as user nobody) and a user nobody";
  }
  const gid_t gid = nobody->pw_gid;
  const group* g = getgrgid(gid);
  ASSERT_NE(g, nullptr);
  DaemonProcess d(test_rig_text("  socket_group: " + std::string(g->gr_name) +
                                "\n  motion_users: [root]\n  motion_groups: []\n"));
  UnixClient root(d.socket());
  ASSERT_EQ(request(root, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const std::string socket = d.socket();
  const pid_t child = fork();
  if (child == 0) {
    if (setgroups(0, nullptr) != 0 || setgid(gid) != 0 || setuid(nobody->pw_uid) != 0) _exit(10);
    UnixClient c(socket);
    if (!c.connected()) _exit(11);
    if (error_code(request(c, {{"cmd", "play"}})) != "permission_denied") _exit(12);
    if (request(c, {{"cmd", "stop"}})["ok"] != true) _exit(13);
    if (request(c, {{"cmd", "abort"}})["ok"] != true) _exit(14);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setuid, 11 connect, 12 play not refused, 13 stop "
                                       "refused, 14 abort refused";
  ASSERT_TRUE(wait_state(root, "idle")) << "the viewer's abort brought the table to rest";
  EXPECT_EQ(request(root, {{"cmd", "status"}})["hydraulics"], "off");
  const std::string log = d.log();
  EXPECT_NE(log.find("'abort' from pid"), std::string::npos) << log;
  EXPECT_NE(log.find("(nobody)"), std::string::npos) << log;
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::safety_paths_test

namespace shake::test::safety_paths_test {
namespace {

/// A folder of `owner` with mode 0700.
fs::path private_dir(const fs::path& parent, const std::string& name, uid_t owner, gid_t group) {
  const fs::path p = parent / name;
  fs::create_directories(p);
  EXPECT_EQ(chown(p.c_str(), owner, group), 0);
  EXPECT_EQ(chmod(p.c_str(), 0700), 0);
  return p;
}

/// A peer (user nobody, with `peer_groups` besides its own) may read and write through the
/// daemon only what it could itself, whichever identity the daemon runs with (`launch`).
void check_files_are_opened_with_the_peers_rights(const std::string& socket_group,
                                                  DaemonProcess::Launch launch,
                                                  const std::vector<gid_t>& peer_groups) {
  const passwd* nobody = getpwnam("nobody");
  ASSERT_NE(nobody, nullptr);
  const uid_t uid = nobody->pw_uid;
  const gid_t gid = nobody->pw_gid;
  DaemonProcess d(test_rig_text("  socket_group: " + socket_group +
                                "\n  motion_users: [nobody]\n  motion_groups: []\n"),
                  std::move(launch));
  const fs::path roots = private_dir(d.dir(), "roots", 0, 0);
  const fs::path mine = private_dir(d.dir(), "nobodys", uid, gid);
  const std::string ref = d.make_reference(2.0);
  {
    // An FRF to save: identified on the rig (as root). Under TSan on a busy machine the
    // identification takes over the 60 s a request waits by default.
    UnixClient root(d.socket());
    ASSERT_EQ(request(root, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true) << d.log();
    ASSERT_EQ(request(root, {{"cmd", "identify"}}, std::chrono::milliseconds(300000))["ok"], true)
        << d.log();
  }
  const std::string socket = d.socket();
  const pid_t child = fork();
  if (child == 0) {
    if (setgroups(peer_groups.size(), peer_groups.data()) != 0 || setgid(gid) != 0 ||
        setuid(uid) != 0) {
      _exit(10);
    }
    UnixClient c(socket);
    if (!c.connected()) _exit(11);
    for (const json& ask :
         {json{{"cmd", "load-frf"}, {"path", "/etc/shadow"}},
          json{{"cmd", "load-reference"}, {"path", "/etc/shadow"}, {"channel", "X1"}}}) {
      const json r = request(c, ask);
      if (error_code(r) != "bad_file") _exit(12);
      if (error_message(r).find("ermission denied") == std::string::npos) _exit(13);
      if (error_message(r).find("root:") != std::string::npos) _exit(14);
    }
    if (error_code(request(c, {{"cmd", "save-frf"}, {"path", (roots / "f.csv").string()}})) !=
        "bad_file") {
      _exit(15);
    }
    if (request(c, {{"cmd", "save-frf"}, {"path", (mine / "f.csv").string()}})["ok"] != true) {
      _exit(16);
    }
    const json denied = request(c, {{"cmd", "campaign"},
                                    {"reference", ref},
                                    {"frf", (mine / "f.csv").string()},
                                    {"iterations", 0},
                                    {"out", (roots / "camp").string()}});
    if (error_code(denied) != "bad_file" ||
        error_message(denied).find("ermission denied") == std::string::npos) {
      _exit(17);
    }
    const json ok = request(c, {{"cmd", "campaign"},
                                {"reference", ref},
                                {"frf", (mine / "f.csv").string()},
                                {"iterations", 0},
                                {"out", (mine / "camp").string()}});
    if (ok["ok"] != true) _exit(18);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "10 setuid, 11 connect, 12 shadow read, 13 not named as permission, 14 shadow quoted, "
         "15 wrote into root's folder, 16 could not write its own, 17 campaign into root's "
         "folder, 18 campaign into its own\n"
      << d.log();
  EXPECT_FALSE(fs::exists(roots / "f.csv"));
  EXPECT_FALSE(fs::exists(roots / "camp"));
  struct stat st {};
  for (const fs::path& p : {mine / "f.csv", mine / "camp", mine / "camp" / "summary.json",
                            mine / "camp" / "iter_0.h5"}) {
    ASSERT_EQ(stat(p.c_str(), &st), 0) << p;
    EXPECT_EQ(st.st_uid, uid) << p << " is the peer's, made with its rights";
  }
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonSafety, FilesARequestNamesAreOpenedWithThePeersRights) {
  // The daemon as root: before, `load-frf /etc/shadow` quoted shadow's second line in its
  // error, and save-frf wrote wherever root may.
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr || getuid() != 0) {
    GTEST_SKIP() << "needs root (to act as user nobody) and a user nobody";
  }
  const group* g = getgrgid(nobody->pw_gid);
  ASSERT_NE(g, nullptr);
  check_files_are_opened_with_the_peers_rights(g->gr_name, {}, {});
}

TEST(DaemonSafety, AnUnprivilegedDaemonWithOnlySetuidAndSetgidOpensFilesWithThePeersRights) {
  // As shaketabled.service runs it: a system user with CAP_SETUID and CAP_SETGID, nothing
  // else (setpriv here, AmbientCapabilities= there). Before, such a daemon refused every file
  // of a peer but itself and root ("not root, so it cannot open files...").
  const passwd* nobody = getpwnam("nobody");
  const passwd* daemon_user = getpwnam("daemon");
  if (nobody == nullptr || daemon_user == nullptr || getuid() != 0) {
    GTEST_SKIP() << "needs root (to start the daemon as user daemon and act as user nobody)";
  }
  const group* g = getgrgid(daemon_user->pw_gid);
  ASSERT_NE(g, nullptr);
  DaemonProcess::Launch launch;
  launch.wrapper = {"setpriv",
                    "--reuid=" + std::to_string(daemon_user->pw_uid),
                    "--regid=" + std::to_string(daemon_user->pw_gid),
                    "--clear-groups",
                    "--inh-caps=-all,+setuid,+setgid",
                    "--ambient-caps=-all,+setuid,+setgid",
                    "--bounding-set=-all,+setuid,+setgid"};
  launch.folder_owner = daemon_user->pw_uid;
  launch.folder_group = daemon_user->pw_gid;
  // The socket is the daemon's group's (as shaketable's is); nobody is given that group to
  // reach it, as an operator is a member of shaketable.
  check_files_are_opened_with_the_peers_rights(g->gr_name, launch, {daemon_user->pw_gid});
}

}  // namespace
}  // namespace shake::test::safety_paths_test
