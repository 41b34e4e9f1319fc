// The state guard, several clients at once, motion permission and `set` on the real daemon.
#include <grp.h>
#include <gtest/gtest.h>
#include <pwd.h>

#include <cstdio>

#include "daemon_process.hpp"

namespace shake::test::state_guard_test {
namespace {

TEST(DaemonStateGuard, MotionBeforeHydraulicsOnIsRefusedNamingTheState) {
  DaemonProcess d;
  UnixClient c(d.socket());
  ASSERT_TRUE(c.connected());
  for (const char* cmd : {"play", "identify"}) {
    const json r = request(c, {{"cmd", cmd}});
    EXPECT_EQ(error_code(r), "wrong_state") << r.dump();
    EXPECT_NE(error_message(r).find("idle"), std::string::npos) << r.dump();
    EXPECT_NE(error_message(r).find("hydraulics"), std::string::npos) << r.dump();
  }
  json r = request(c, {{"cmd", "iterate"}, {"iterations", 2}});
  EXPECT_EQ(error_code(r), "wrong_state");
  // Bringing the table to rest is never refused: at rest already, it does nothing.
  EXPECT_EQ(request(c, {{"cmd", "stop"}})["stopping"], nullptr);
  EXPECT_EQ(request(c, {{"cmd", "abort"}})["aborted"], nullptr);
  EXPECT_EQ(error_code(request(c, {{"cmd", "reset"}})), "wrong_state");
  EXPECT_EQ(request(c, {{"cmd", "status"}})["tick"], 0) << "nothing moved";

  // Through shakectl: the refusal is exit 1 with the message; usage errors exit 2.
  const auto play = d.ctl("play");
  EXPECT_EQ(play.exit_code, 1) << play.output;
  EXPECT_NE(play.output.find("wrong_state"), std::string::npos) << play.output;
  EXPECT_EQ(d.ctl("hydraulics maybe").exit_code, 2);
  EXPECT_EQ(d.ctl("campaign --out x").exit_code, 2);
  // An argument that is not UTF-8 is a usage error (before: the JSON writer threw and shakectl
  // died with std::terminate once connected; found by fuzz_shakectl_args).
  const auto not_utf8 = d.ctl("load-frf \"$(printf '/tmp/\\377.csv')\"");
  EXPECT_EQ(not_utf8.exit_code, 2) << not_utf8.output;
  EXPECT_NE(not_utf8.output.find("is not valid UTF-8"), std::string::npos) << not_utf8.output;
  // An empty path likewise (before: std::filesystem::absolute threw, std::terminate).
  for (const char* args : {"load-frf ''", "campaign --resume ''"}) {
    const auto empty = d.ctl(args);
    EXPECT_EQ(empty.exit_code, 2) << args << ": " << empty.output;
    EXPECT_NE(empty.output.find("is empty: give a file's path"), std::string::npos)
        << args << ": " << empty.output;
  }
  EXPECT_EQ(run_process(std::string(SHAKECTL) + " --socket " + (d.dir() / "none.sock").string() +
                        " status")
                .exit_code,
            3);

  // Armed: the job commands check their inputs; a second hydraulics on is a no-op.
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  EXPECT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["already"], true);
  EXPECT_EQ(error_code(request(c, {{"cmd", "play"}})), "no_drive");
  EXPECT_EQ(error_code(request(c, {{"cmd", "iterate"}, {"iterations", 2}})), "no_reference");

  // set: validated, swapped in, the old value reported; a bad one changes nothing.
  r = request(c, {{"cmd", "set"}, {"path", "servo.gains.x.kp"}, {"value", 15.0}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["applies"], "now");
  r = request(c, {{"cmd", "set"}, {"path", "servo.gains.x.kp"}, {"value", 16.0}});
  EXPECT_EQ(r["old"], 15.0);
  r = request(c, {{"cmd", "set"}, {"path", "servo.valve_limit"}, {"value", 1.5}});
  EXPECT_EQ(error_code(r), "bad_value");
  EXPECT_NE(error_message(r).find("(0, 1]"), std::string::npos) << r.dump();
  r = request(c, {{"cmd", "set"}, {"path", "limits.valve_command"}, {"value", 0.9}});
  EXPECT_EQ(r["applies"], "to the next run");
  EXPECT_EQ(error_code(request(c, {{"cmd", "set"}, {"path", "servo.gains.w.kp"}, {"value", 1}})),
            "bad_value");

  // abort in Armed: valves ramp to null, then the pressure goes off.
  EXPECT_EQ(request(c, {{"cmd", "abort"}})["ok"], true);
  bool idle = false;
  for (int i = 0; i < 200 && !idle; ++i) {
    const json s = request(c, {{"cmd", "status"}});
    idle = s["state"] == "idle" && s["hydraulics"] == "off" && s["job"].is_null();
    if (!idle) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(idle);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonStateGuard, TheNextJobMayStartAsSoonAsTheReplyOfTheLastArrives) {
  // Regression: the reply used to go out while the job thread still counted the job as
  // running, so an immediate next command could get `busy`.
  DaemonProcess d;
  UnixClient c(d.socket());
  for (int i = 0; i < 5; ++i) {
    const json on = request(c, {{"cmd", "hydraulics"}, {"state", "on"}});
    ASSERT_EQ(on["ok"], true) << i << ": " << on.dump();
    const json off = request(c, {{"cmd", "hydraulics"}, {"state", "off"}});
    ASSERT_EQ(off["ok"], true) << i << ": " << off.dump();
  }
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonStateGuard, StatusFromASecondClientWhileACampaignRuns) {
  DaemonProcess d;
  const std::string ref = d.make_reference(4.0);
  UnixClient a(d.socket());
  UnixClient b(d.socket());
  ASSERT_TRUE(a.connected() && b.connected());
  ASSERT_EQ(request(a, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  // While the table holds, a servo gain may change (same value: same figures).
  const double kp_z =
      request(b, {{"cmd", "set"}, {"path", "servo.gains.z.kp"}, {"value", 12.0}})["old"];
  ASSERT_EQ(request(b, {{"cmd", "set"}, {"path", "servo.gains.z.kp"}, {"value", kp_z}})["ok"],
            true);
  a.send_line(json{{"id", "camp"},
                   {"cmd", "campaign"},
                   {"reference", ref},
                   {"identify", true},
                   {"method", "adaptive"},
                   {"iterations", 2},
                   {"out", (d.dir() / "camp").string()}}
                  .dump());
  std::set<std::string> seen;
  int statuses = 0;
  double slowest_s = 0;
  bool refused_second = false, refused_set_while_running = false, limit_set = false;
  std::optional<std::string> reply;
  while (!reply) {
    const auto t0 = std::chrono::steady_clock::now();
    const json s = request(b, {{"cmd", "status"}}, std::chrono::milliseconds(5000));
    slowest_s = std::max(
        slowest_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_EQ(s["ok"], true) << s.dump();
    ++statuses;
    seen.insert(s["state"].get<std::string>());
    if (s["state"] == "running" && !refused_set_while_running) {
      // A gain changed under a playing drive changes the loop it was iterated for: refused.
      // A limit applies to the next run: taken.
      const json set = request(b, {{"cmd", "set"}, {"path", "servo.gains.z.kp"}, {"value", kp_z}});
      refused_set_while_running = error_code(set) == "wrong_state";
      const json limit =
          request(b, {{"cmd", "set"}, {"path", "limits.valve_command"}, {"value", 0.95}});
      limit_set = limit["ok"] == true && limit["applies"] == "to the next run";
    }
    if (s["job"] == "campaign" && !refused_second) {
      const json r = request(b, {{"cmd", "campaign"},
                                 {"reference", ref},
                                 {"iterations", 1},
                                 {"out", (d.dir() / "camp2").string()}});
      refused_second = error_code(r) == "wrong_state" || error_code(r) == "busy";
    }
    reply = a.read_line(std::chrono::milliseconds(20));
  }
  const json r = json::parse(*reply);
  EXPECT_EQ(r["id"], "camp");
  // How well the bare tables converge is not this test's business; that the campaign ran is.
  EXPECT_TRUE(r["ok"] == true || r["result"] == "diverged") << r.dump();
  EXPECT_TRUE(fs::exists(d.dir() / "camp" / "iter_1.h5"));
  EXPECT_GT(statuses, 5);
  EXPECT_TRUE(seen.count("running")) << "status answered while a run played";
  EXPECT_TRUE(seen.count("computing"));
  EXPECT_LT(slowest_s, 1.0) << "the socket thread never waits for a run";
  std::printf("status during a campaign: %d replies, slowest %.1f ms\n", statuses, 1e3 * slowest_s);
  EXPECT_TRUE(refused_second);
  EXPECT_TRUE(refused_set_while_running);
  EXPECT_TRUE(limit_set);
  EXPECT_FALSE(fs::exists(d.dir() / "camp2"));
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonStateGuard, MotionCommandsNeedAConfiguredUserOrGroup) {
  // A peer that is neither root nor configured may read status but not move the table.
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr || getuid() != 0) {
    GTEST_SKIP() << "needs root (to act as user nobody) and a user nobody";
  }
  const gid_t gid = nobody->pw_gid;
  const group* g = getgrgid(gid);
  ASSERT_NE(g, nullptr);
  DaemonProcess d(test_rig_text("  socket_group: " + std::string(g->gr_name) +
                                "\n  motion_users: [root]\n  motion_groups: []\n"));
  const std::string socket = d.socket();
  // The child connects as nobody and reports what it got in its exit status.
  const pid_t child = fork();
  if (child == 0) {
    if (setgroups(0, nullptr) != 0 || setgid(gid) != 0 || setuid(nobody->pw_uid) != 0) _exit(10);
    UnixClient c(socket);
    if (!c.connected()) _exit(11);
    if (request(c, {{"cmd", "status"}})["ok"] != true) _exit(12);
    const json r = request(c, {{"cmd", "hydraulics"}, {"state", "on"}});
    if (error_code(r) != "permission_denied") _exit(13);
    if (request(c, {{"cmd", "status"}})["hydraulics"] != "off") _exit(14);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setuid, 11 connect, 12 status, 13 not refused, "
                                       "14 moved";
  const std::string log = d.log();
  EXPECT_NE(log.find("'hydraulics' from pid"), std::string::npos) << log;
  EXPECT_NE(log.find("(nobody)"), std::string::npos) << "peer credentials logged: " << log;
  EXPECT_NE(log.find("permission denied"), std::string::npos) << log;
  // Root may (and is logged with its credentials).
  UnixClient root(socket);
  EXPECT_EQ(request(root, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::state_guard_test
